#include "teacher_bot/advice_teacher.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

int sign_of(double v) {
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

AdviceTeacher::AdviceTeacher(AdviceTeacherOptions o) : options_(o) {
  const bool ok = o.max_rounds >= 1 && o.patience >= 1 && o.min_swing_factor > 0 &&
                  o.max_swing_factor <= 1 && o.min_swing_factor <= o.max_swing_factor &&
                  o.large_sway_m > 0 && o.feet_distance_step_mm > 0 && o.arms_step_rad > 0 &&
                  o.stumble_share >= 0 && o.stumble_share <= 1;
  if (!ok) {
    throw InputError(
        "advice teacher: options out of range (max_rounds and patience at least 1, swing factors "
        "in (0, 1] with min <= max, sway and steps positive, stumble_share in [0, 1])");
  }
}

void AdviceTeacher::start(const SeenExecution& initial) {
  initial.median_distance_m();  // refuses an empty execution
  current_ = initial;
  pending_.reset();
  rejected_.clear();
  history_.clear();
  rounds_without_gain_ = 0;
  stopped_ = false;
  stop_reason_.clear();
}

double AdviceTeacher::current_median_m() const {
  if (!current_) throw std::logic_error("advice teacher: start() has not been called");
  return current_->median_distance_m();
}

void AdviceTeacher::stop(std::string reason) {
  stopped_ = true;
  stop_reason_ = std::move(reason);
  pending_.reset();
}

std::vector<AdviceChoice> AdviceTeacher::candidates(const SeenExecution& seen) const {
  int sideways = 0, forward = 0, backward = 0, stumbling = 0;
  std::vector<double> sway_m;
  for (const SeenTrial& t : seen.trials) {
    sway_m.push_back(t.lateral_sway_m);
    if (t.stumbles > 0) ++stumbling;
    if (!t.fell) continue;
    if (t.fall == SeenFall::kLeft || t.fall == SeenFall::kRight) ++sideways;
    if (t.fall == SeenFall::kForward) ++forward;
    if (t.fall == SeenFall::kBackward) ++backward;
  }
  const double sway = median(sway_m);
  const bool feet_catch =
      stumbling > 0 && static_cast<double>(stumbling) >=
                           options_.stumble_share * static_cast<double>(seen.trials.size());
  const double f = std::clamp(options_.large_sway_m / std::max(sway, 1e-12),
                              options_.min_swing_factor, options_.max_swing_factor);
  const std::string n = std::to_string(seen.trials.size());
  const std::string sway_text = "median lateral sway " + fmt(1000 * sway) + " mm";

  const AdviceChoice less_swing{"ScaleSwing", f, ""};
  const AdviceChoice wider{"ChangeFeetDistance", options_.feet_distance_step_mm, ""};
  const AdviceChoice raise{"SetArms", options_.arms_step_rad, ""};
  const AdviceChoice lower{"SetArms", -options_.arms_step_rad, ""};

  std::vector<AdviceChoice> out;
  std::string why;
  if (sideways >= forward + backward) {
    why = std::to_string(sideways) + " of " + n + " trials fell sideways, " + sway_text;
    if (sway > options_.large_sway_m) {
      out = {less_swing, wider, raise};
      why += " (large): less swing";
    } else {
      out = {wider, less_swing, raise};
      why += " (small): wider stance";
    }
  } else if (feet_catch) {
    why = std::to_string(forward + backward) + " of " + n + " trials fell forward/backward and " +
          std::to_string(stumbling) + " stumbled: wider stance";
    out = {wider, forward >= backward ? raise : lower, less_swing};
  } else if (forward >= backward) {
    why = std::to_string(forward) + " of " + n + " trials pitched forward: arms";
    out = {raise, lower, wider};
  } else {
    why = std::to_string(backward) + " of " + n + " trials pitched backward: arms";
    out = {lower, raise, wider};
  }
  // The first candidate is what the observation calls for; the others are tried once it did not
  // help, and say so.
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].reason = i == 0 ? why : why + "; that did not help, so " + out[i].op + " next";
  }
  return out;
}

std::optional<AdviceChoice> AdviceTeacher::advise() {
  if (!current_) throw std::logic_error("advice teacher: start() has not been called");
  if (stopped_) return std::nullopt;
  if (pending_) return pending_;
  const bool any_fell = std::any_of(current_->trials.begin(), current_->trials.end(),
                                    [](const SeenTrial& t) { return t.fell; });
  if (!any_fell) {
    stop("no trial fell: nothing left to correct");
    return std::nullopt;
  }
  for (const AdviceChoice& c : candidates(*current_)) {
    if (rejected_.count({c.op, sign_of(c.value)}) == 0) {
      pending_ = c;
      return pending_;
    }
  }
  stop("every operator that fits what was seen has been tried on this cycle without gain");
  return std::nullopt;
}

bool AdviceTeacher::judge(const SeenExecution& advised) {
  if (!pending_) throw std::logic_error("advice teacher: judge() without pending advice");
  AdviceRound r;
  r.round = rounds() + 1;
  r.advice = *pending_;
  r.median_before_m = current_->median_distance_m();
  r.median_after_m = advised.median_distance_m();
  r.kept = r.median_after_m > r.median_before_m;
  history_.push_back(r);
  if (r.kept) {
    current_ = advised;
    rejected_.clear();
    rounds_without_gain_ = 0;
  } else {
    rejected_.insert({pending_->op, sign_of(pending_->value)});
    ++rounds_without_gain_;
  }
  pending_.reset();
  if (rounds() >= options_.max_rounds) {
    stop("reached the limit of " + std::to_string(options_.max_rounds) + " rounds");
  } else if (rounds_without_gain_ >= options_.patience) {
    stop("no improvement in " + std::to_string(rounds_without_gain_) + " rounds");
  }
  return r.kept;
}

}  // namespace gaitcoach::teacher
