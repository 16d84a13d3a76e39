#include "teacher_bot/wiimote.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

// Decisions this close to due count as due: times are sums of control periods.
constexpr double kTimeSlack_s = 1e-9;

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

}  // namespace

WiimoteMapping::WiimoteMapping(double gamma_mm_per_rad, HandleAngles neutral)
    : gamma_mm_per_rad_(gamma_mm_per_rad), neutral_(neutral) {
  require(std::isfinite(gamma_mm_per_rad) && gamma_mm_per_rad > 0,
          "Wiimote mapping: gamma must be a positive number of mm per radian, got " +
              std::to_string(gamma_mm_per_rad));
  for (double a : neutral.as_array()) {
    require(std::isfinite(a), "Wiimote mapping: the neutral handle angles must be finite");
  }
}

FootCorrection WiimoteMapping::correction(const HandleAngles& angles) const {
  const auto a = angles.as_array();
  const auto n = neutral_.as_array();
  std::array<double, 4> mm{};
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = gamma_mm_per_rad_ * (a[i] - n[i]);
  return FootCorrection::from_array(mm);
}

HandleAngles WiimoteMapping::angles_for(const FootCorrection& correction) const {
  const auto mm = correction.as_array();
  const auto n = neutral_.as_array();
  std::array<double, 4> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = n[i] + mm[i] / gamma_mm_per_rad_;
  return HandleAngles::from_array(a);
}

HandModel::HandModel(HandOptions options, HandleAngles neutral, std::uint64_t seed)
    : options_(options), neutral_(neutral) {
  require(std::isfinite(options.reaction_delay_s) && options.reaction_delay_s >= 0,
          "hand model: reaction_delay_s must be a non-negative number of seconds");
  require(std::isfinite(options.noise_rad) && options.noise_rad >= 0,
          "hand model: noise_rad must be a non-negative number of radians");
  require(std::isfinite(options.noise_correlation_s) && options.noise_correlation_s > 0,
          "hand model: noise_correlation_s must be a positive number of seconds");
  require(std::isfinite(options.range_rad) && options.range_rad > 0,
          "hand model: range_rad must be a positive number of radians");
  require(std::isfinite(options.max_rate_radps) && options.max_rate_radps > 0,
          "hand model: max_rate_radps must be a positive number of radians per second");
  reset(seed);
}

void HandModel::reset(std::uint64_t seed) {
  rng_.seed(seed);
  pending_.clear();
  target_ = neutral_;
  held_ = neutral_;
  noise_rad_.fill(0.0);
  last_time_s_ = 0.0;
  started_ = false;
}

HandleAngles HandModel::move(const HandleAngles& desired, double time_s) {
  require(std::isfinite(time_s), "hand model: the time must be finite");
  require(!started_ || time_s >= last_time_s_, "hand model: time went back from " +
                                                   std::to_string(last_time_s_) + " s to " +
                                                   std::to_string(time_s) + " s");
  const double dt_s = started_ ? time_s - last_time_s_ : 0.0;

  pending_.push_back({time_s, desired});
  while (!pending_.empty() &&
         pending_.front().time_s <= time_s - options_.reaction_delay_s + kTimeSlack_s) {
    target_ = pending_.front().desired;
    pending_.pop_front();
  }

  // The same number of draws every call, so that a run's noise depends on its seed alone.
  std::normal_distribution<double> normal(0.0, 1.0);
  const double keep = std::exp(-dt_s / options_.noise_correlation_s);
  const double fresh = started_ ? std::sqrt(1.0 - keep * keep) : 1.0;
  for (double& n : noise_rad_) {
    const double xi = normal(rng_);
    n = (started_ ? keep * n : 0.0) + fresh * options_.noise_rad * xi;
  }

  const auto target = target_.as_array();
  const auto centre = neutral_.as_array();
  auto held = held_.as_array();
  const double max_step_rad = options_.max_rate_radps * dt_s;
  for (std::size_t i = 0; i < held.size(); ++i) {
    const double aim = std::clamp(target[i] + noise_rad_[i], centre[i] - options_.range_rad,
                                  centre[i] + options_.range_rad);
    held[i] += std::clamp(aim - held[i], -max_step_rad, max_step_rad);
  }
  held_ = HandleAngles::from_array(held);
  last_time_s_ = time_s;
  started_ = true;
  return held_;
}

}  // namespace gaitcoach::teacher
