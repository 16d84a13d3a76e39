#include "teacher_bot/person_teacher.hpp"

#include <algorithm>
#include <cmath>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

struct PersonOption {
  const char* name;
  double PersonOptions::*field;
};

constexpr PersonOption kPersonOptions[] = {
    {"filter_s", &PersonOptions::filter_s},
    {"max_rate_radps", &PersonOptions::max_rate_radps},
    {"range_rad", &PersonOptions::range_rad},
    {"gamma_mm_per_rad", &PersonOptions::gamma_mm_per_rad},
    {"joint_rad_per_handle_rad", &PersonOptions::joint_rad_per_handle_rad},
};

const PersonOptions& checked(const PersonOptions& o) {
  for (const PersonOption& n : kPersonOptions) {
    const double v = o.*n.field;
    const bool zero_ok = n.field == &PersonOptions::filter_s;
    if (!std::isfinite(v) || v < 0 || (v == 0 && !zero_ok)) {
      throw InputError(std::string("person teacher: ") + n.name + " must be a " +
                       (zero_ok ? "non-negative" : "positive") + " number, got " +
                       std::to_string(v));
    }
  }
  return o;
}

// The four applied values in a fixed order, for the rate limit.
std::array<double, 4> values(const HandsTilt& t) {
  return {t.wiimote.roll_rad, t.wiimote.pitch_rad, t.nunchuk.roll_rad, t.nunchuk.pitch_rad};
}
HandsTilt from_values(const std::array<double, 4>& v) {
  return {{v[0], v[1]}, {v[2], v[3]}};
}

}  // namespace

void set_person_option(PersonOptions& options, const std::string& name, double value) {
  for (const PersonOption& n : kPersonOptions) {
    if (name == n.name) {
      options.*n.field = value;
      return;
    }
  }
  std::string known;
  for (const PersonOption& n : kPersonOptions)
    known += std::string(known.empty() ? "" : ", ") + n.name;
  throw InputError("person teacher: no option '" + name + "' (the options: " + known + ")");
}

std::vector<std::string> person_option_names() {
  std::vector<std::string> names;
  for (const PersonOption& n : kPersonOptions) names.emplace_back(n.name);
  return names;
}

HandleAngles foot_handle_angles(const HandsTilt& t) {
  HandleAngles a;
  a.nunchuk_yaw_rad = t.nunchuk.pitch_rad;
  // 0.0 - x, not -x: no "-0" in the recordings of an unturned handle.
  a.nunchuk_pitch_rad = 0.0 - t.nunchuk.roll_rad;
  a.wiimote_yaw_rad = t.wiimote.pitch_rad;
  a.wiimote_pitch_rad = 0.0 - t.wiimote.roll_rad;
  return a;
}

HipCorrection hip_correction(const HandsTilt& t, double k) {
  return {0.0 - k * t.nunchuk.roll_rad, 0.0 - k * t.nunchuk.pitch_rad, 0.0 - k * t.wiimote.roll_rad,
          0.0 - k * t.wiimote.pitch_rad};
}

PersonHands::PersonHands(HandSource& source, PersonOptions options)
    : source_(source),
      options_(checked(options)),
      wiimote_filter_(options.filter_s),
      nunchuk_filter_(options.filter_s) {}

void PersonHands::restart() {
  applied_ = {};
  request_ = TeacherRequest::kNone;
}

void PersonHands::update(double now_s) {
  const double dt_s = started_ ? std::max(0.0, now_s - last_now_s_) : 0.0;
  started_ = true;
  last_now_s_ = std::max(last_now_s_, now_s);
  request_ = TeacherRequest::kNone;
  const auto ask = [&](TeacherRequest r) {
    if (static_cast<int>(r) > static_cast<int>(request_)) request_ = r;
  };

  for (const HandEvent& e : source_.poll(now_s)) {
    const Eigen::Vector3d a(e.accel_g[0], e.accel_g[1], e.accel_g[2]);
    if (e.handle == Handle::kNunchuk) {
      nunchuk_filter_.add(e.time_s, a);
      continue;
    }
    wiimote_filter_.add(e.time_s, a);
    const std::uint32_t pressed = e.buttons & ~buttons_;
    buttons_ = e.buttons;
    if (pressed & person_button::kNeutral) {
      // Both handles must have been heard from, and each be held so that it has a "right".
      const auto& w = wiimote_filter_.gravity();
      const auto& n = nunchuk_filter_.gravity();
      if (w && n && tilt_from_neutral(*w, *w) && tilt_from_neutral(*n, *n)) {
        wiimote_neutral_ = *w;
        nunchuk_neutral_ = *n;
        neutral_known_ = true;
      }
    }
    if (pressed & person_button::kEndRun) ask(TeacherRequest::kEndRun);
    if (pressed & person_button::kEndSession) ask(TeacherRequest::kEndSession);
  }
  if (source_.finished()) ask(TeacherRequest::kEndRecording);

  held_ = {};
  if (neutral_known_) {
    if (const auto t = tilt_from_neutral(wiimote_neutral_, *wiimote_filter_.gravity())) {
      held_.wiimote = *t;
    }
    if (const auto t = tilt_from_neutral(nunchuk_neutral_, *nunchuk_filter_.gravity())) {
      held_.nunchuk = *t;
    }
  }
  const auto held = values(held_);
  auto applied = values(applied_);
  const double max_step = options_.max_rate_radps * dt_s;
  for (std::size_t i = 0; i < applied.size(); ++i) {
    const double target =
        correcting() ? std::clamp(held[i], -options_.range_rad, options_.range_rad) : 0.0;
    applied[i] += std::clamp(target - applied[i], -max_step, max_step);
  }
  applied_ = from_values(applied);
}

PersonTeacher::PersonTeacher(HandSource& source, PersonOptions options)
    : hands_(source, options), mapping_(hands_.options().gamma_mm_per_rad) {}

void PersonTeacher::reset(std::uint64_t) {
  run_start_s_ = clock_s_;
  hands_.restart();
}

FootCorrection PersonTeacher::correct(const Observation&, double time_s) {
  clock_s_ = std::max(clock_s_, run_start_s_ + time_s);
  hands_.update(clock_s_);
  return mapping_.correction(foot_handle_angles(hands_.applied()));
}

std::vector<std::pair<std::string, double>> PersonTeacher::parameters() const {
  const PersonOptions& o = hands_.options();
  return {{"filter_s", o.filter_s},
          {"max_rate_radps", o.max_rate_radps},
          {"range_rad", o.range_rad},
          {"gamma_mm_per_rad", o.gamma_mm_per_rad}};
}

PersonHipTeacher::PersonHipTeacher(HandSource& source, PersonOptions options)
    : hands_(source, options) {}

void PersonHipTeacher::reset(std::uint64_t) {
  run_start_s_ = clock_s_;
  hands_.restart();
}

HipCorrection PersonHipTeacher::correct(const Observation&, double time_s) {
  clock_s_ = std::max(clock_s_, run_start_s_ + time_s);
  hands_.update(clock_s_);
  return hip_correction(hands_.applied(), hands_.options().joint_rad_per_handle_rad);
}

std::vector<std::pair<std::string, double>> PersonHipTeacher::parameters() const {
  const PersonOptions& o = hands_.options();
  return {{"filter_s", o.filter_s},
          {"max_rate_radps", o.max_rate_radps},
          {"range_rad", o.range_rad},
          {"joint_rad_per_handle_rad", o.joint_rad_per_handle_rad}};
}

}  // namespace gaitcoach::teacher
