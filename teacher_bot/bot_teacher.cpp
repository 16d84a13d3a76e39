#include "teacher_bot/bot_teacher.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

void require_non_negative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0)) {
    throw InputError(std::string("bot teacher: ") + name + " must be a non-negative number, got " +
                     std::to_string(v));
  }
}

constexpr int kFeet = 1;    // BotTeacher
constexpr int kJoints = 2;  // BotHipTeacher

// Every option by the name the demonstration's log gives it.
struct NamedOption {
  const char* name;
  double& (*field)(BotTeacherOptions&);
  int interfaces = kFeet | kJoints;  // which teachers use it
};

const NamedOption kOptions[] = {
    {"roll_gain_mm_per_rad", [](BotTeacherOptions& o) -> double& { return o.roll_gain_mm_per_rad; },
     kFeet},
    {"pitch_gain_mm_per_rad",
     [](BotTeacherOptions& o) -> double& { return o.pitch_gain_mm_per_rad; }, kFeet},
    {"lookahead_s", [](BotTeacherOptions& o) -> double& { return o.lookahead_s; }, kFeet},
    {"roll_deadband_rad", [](BotTeacherOptions& o) -> double& { return o.roll_deadband_rad; },
     kFeet},
    {"pitch_deadband_rad", [](BotTeacherOptions& o) -> double& { return o.pitch_deadband_rad; },
     kFeet},
    {"usual_tilt_s", [](BotTeacherOptions& o) -> double& { return o.usual_tilt_s; }, kFeet},
    {"perception_s", [](BotTeacherOptions& o) -> double& { return o.perception_s; }, kFeet},
    {"stance_roll_share", [](BotTeacherOptions& o) -> double& { return o.stance_roll_share; },
     kFeet},
    {"lean_roll_gain_mm_per_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_roll_gain_mm_per_rad; }, kFeet},
    {"lean_pitch_gain_mm_per_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_pitch_gain_mm_per_rad; }, kFeet},
    {"lean_s", [](BotTeacherOptions& o) -> double& { return o.lean_s; }},
    {"lean_roll_deadband_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_roll_deadband_rad; }},
    {"lean_pitch_deadband_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_pitch_deadband_rad; }},
    {"lean_reference_start_s",
     [](BotTeacherOptions& o) -> double& { return o.lean_reference_start_s; }},
    {"lean_reference_end_s",
     [](BotTeacherOptions& o) -> double& { return o.lean_reference_end_s; }},
    {"lean_reference_roll_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_reference_roll_rad; }},
    {"lean_reference_pitch_rad",
     [](BotTeacherOptions& o) -> double& { return o.lean_reference_pitch_rad; }},
    {"gamma_mm_per_rad", [](BotTeacherOptions& o) -> double& { return o.gamma_mm_per_rad; }, kFeet},
    {"reaction_delay_s", [](BotTeacherOptions& o) -> double& { return o.hands.reaction_delay_s; }},
    {"hand_noise_rad", [](BotTeacherOptions& o) -> double& { return o.hands.noise_rad; }},
    {"hand_noise_correlation_s",
     [](BotTeacherOptions& o) -> double& { return o.hands.noise_correlation_s; }},
    {"hand_range_rad", [](BotTeacherOptions& o) -> double& { return o.hands.range_rad; }},
    {"hand_max_rate_radps", [](BotTeacherOptions& o) -> double& { return o.hands.max_rate_radps; }},
    {"lean_roll_joint_gain", [](BotTeacherOptions& o) -> double& { return o.lean_roll_joint_gain; },
     kJoints},
    {"lean_pitch_joint_gain",
     [](BotTeacherOptions& o) -> double& { return o.lean_pitch_joint_gain; }, kJoints},
    {"joint_rad_per_handle_rad",
     [](BotTeacherOptions& o) -> double& { return o.joint_rad_per_handle_rad; }, kJoints},
};

std::vector<std::pair<std::string, double>> named_parameters(BotTeacherOptions copy,
                                                             int interface) {
  std::vector<std::pair<std::string, double>> out;
  for (const NamedOption& o : kOptions) {
    if (o.interfaces & interface) out.emplace_back(o.name, o.field(copy));
  }
  return out;
}

// The checks of the options both teachers use: the lean trim's.
void check_lean_options(const BotTeacherOptions& options) {
  require_non_negative(options.lean_roll_deadband_rad, "lean_roll_deadband_rad");
  require_non_negative(options.lean_pitch_deadband_rad, "lean_pitch_deadband_rad");
  require_non_negative(options.lean_reference_start_s, "lean_reference_start_s");
  if (!(std::isfinite(options.lean_s) && options.lean_s > 0)) {
    throw InputError("bot teacher: lean_s must be a positive number of seconds");
  }
  if (!(std::isfinite(options.lean_reference_end_s) &&
        options.lean_reference_end_s > options.lean_reference_start_s)) {
    throw InputError("bot teacher: lean_reference_end_s must come after lean_reference_start_s");
  }
  if (std::isinf(options.lean_reference_roll_rad) || std::isinf(options.lean_reference_pitch_rad)) {
    throw InputError("bot teacher: the lean references must be finite (or NaN: not known)");
  }
}

// Mixes the run's seed so that the hands' noise is not the robot's noise stream.
std::uint64_t hand_seed(std::uint64_t seed) {
  return seed * 0x9E3779B97F4A7C15ULL + 0x7EAC4E7ULL;
}

}  // namespace

BotTeacher::BotTeacher(BotTeacherOptions options, std::uint64_t seed)
    : options_(options),
      mapping_(options.gamma_mm_per_rad),
      hands_(options.hands, HandleAngles{}, hand_seed(seed)),
      lean_trim_(lean_trim_options(options)) {
  require_non_negative(options.roll_gain_mm_per_rad, "roll_gain_mm_per_rad");
  require_non_negative(options.pitch_gain_mm_per_rad, "pitch_gain_mm_per_rad");
  require_non_negative(options.lookahead_s, "lookahead_s");
  require_non_negative(options.roll_deadband_rad, "roll_deadband_rad");
  require_non_negative(options.pitch_deadband_rad, "pitch_deadband_rad");
  require_non_negative(options.perception_s, "perception_s");
  require_non_negative(options.stance_roll_share, "stance_roll_share");
  check_lean_options(options);
  if (!std::isfinite(options.lean_roll_gain_mm_per_rad) ||
      !std::isfinite(options.lean_pitch_gain_mm_per_rad)) {
    throw InputError("bot teacher: the lean gains must be finite numbers");
  }
  if (!(std::isfinite(options.usual_tilt_s) && options.usual_tilt_s > 0)) {
    throw InputError("bot teacher: usual_tilt_s must be a positive number of seconds");
  }
}

void BotTeacher::reset(std::uint64_t seed) {
  hands_.reset(hand_seed(seed));
  usual_roll_rad_.reset();
  usual_pitch_rad_.reset();
  perceived_.fill(0.0);
  lean_trim_.reset();
  last_time_s_ = 0.0;
  wanted_ = {};
}

FootCorrection BotTeacher::correct(const Observation& seen, double time_s) {
  const bool first = !usual_roll_rad_;
  const double dt_s = first ? 0.0 : std::max(0.0, time_s - last_time_s_);
  last_time_s_ = time_s;
  // The teacher judges tilt against how the robot usually looks while walking.
  if (first) {
    usual_roll_rad_ = seen.torso_roll_rad;
    usual_pitch_rad_ = seen.torso_pitch_rad;
  } else {
    const double w = 1.0 - std::exp(-dt_s / options_.usual_tilt_s);
    *usual_roll_rad_ += w * (seen.torso_roll_rad - *usual_roll_rad_);
    *usual_pitch_rad_ += w * (seen.torso_pitch_rad - *usual_pitch_rad_);
  }

  // Tilt rates as seen from behind the robot: the angular velocity in its heading frame.
  const double c = std::cos(seen.torso_yaw_rad), s = std::sin(seen.torso_yaw_rad);
  const Eigen::Vector3d& w = seen.torso_angular_velocity_radps;
  const std::array<double, 4> now{seen.torso_roll_rad - *usual_roll_rad_,
                                  seen.torso_pitch_rad - *usual_pitch_rad_, c * w.x() + s * w.y(),
                                  -s * w.x() + c * w.y()};
  const double keep =
      first ? 0.0 : (options_.perception_s > 0 ? std::exp(-dt_s / options_.perception_s) : 0.0);
  for (std::size_t i = 0; i < now.size(); ++i) {
    perceived_[i] = keep * perceived_[i] + (1.0 - keep) * now[i];
  }

  // The lean, against what the robot looked like walking well.
  double lean_y_mm = 0.0, lean_x_mm = 0.0;
  if (const auto lean =
          lean_trim_.update(seen.torso_roll_rad, seen.torso_pitch_rad, time_s, dt_s, first)) {
    lean_y_mm = -options_.lean_roll_gain_mm_per_rad * (*lean)[0];
    lean_x_mm = options_.lean_pitch_gain_mm_per_rad * (*lean)[1];
  }

  const double roll_ahead_rad = perceived_[0] + options_.lookahead_s * perceived_[2];
  const double pitch_ahead_rad = perceived_[1] + options_.lookahead_s * perceived_[3];
  const double y_mm =
      -options_.roll_gain_mm_per_rad * beyond_deadband(roll_ahead_rad, options_.roll_deadband_rad);
  const double x_mm = options_.pitch_gain_mm_per_rad *
                      beyond_deadband(pitch_ahead_rad, options_.pitch_deadband_rad);
  if (seen.fallen) {
    wanted_ = {};
  } else {
    // Sideways, a foot on the floor can only tilt the torso; the free foot can step under it.
    const double left_share =
        seen.left_contact && !seen.right_contact ? options_.stance_roll_share : 1.0;
    const double right_share =
        seen.right_contact && !seen.left_contact ? options_.stance_roll_share : 1.0;
    wanted_ = {x_mm + lean_x_mm, left_share * y_mm + lean_y_mm, x_mm + lean_x_mm,
               right_share * y_mm + lean_y_mm};
  }

  const HandleAngles held = hands_.move(mapping_.angles_for(wanted_), time_s);
  return mapping_.correction(held);
}

std::vector<std::pair<std::string, double>> BotTeacher::parameters() const {
  return named_parameters(options_, kFeet);
}

LeanTrimOptions lean_trim_options(const BotTeacherOptions& options) {
  LeanTrimOptions o;
  o.lean_s = options.lean_s;
  o.roll_deadband_rad = options.lean_roll_deadband_rad;
  o.pitch_deadband_rad = options.lean_pitch_deadband_rad;
  o.reference_start_s = options.lean_reference_start_s;
  o.reference_end_s = options.lean_reference_end_s;
  o.reference_roll_rad = options.lean_reference_roll_rad;
  o.reference_pitch_rad = options.lean_reference_pitch_rad;
  return o;
}

BotHipTeacher::BotHipTeacher(BotTeacherOptions options, std::uint64_t seed)
    : options_(options),
      hands_(options.hands, HandleAngles{}, hand_seed(seed)),
      lean_trim_(lean_trim_options(options)) {
  if (options.roll_gain_mm_per_rad != 0 || options.pitch_gain_mm_per_rad != 0) {
    throw InputError(
        "bot teacher: the joints interface has only the lean trim; roll_gain_mm_per_rad and "
        "pitch_gain_mm_per_rad (the fast part, in mm of foot) must be 0");
  }
  check_lean_options(options);
  if (!std::isfinite(options.lean_roll_joint_gain) ||
      !std::isfinite(options.lean_pitch_joint_gain)) {
    throw InputError("bot teacher: the joint lean gains must be finite numbers");
  }
  if (!(std::isfinite(options.joint_rad_per_handle_rad) && options.joint_rad_per_handle_rad > 0)) {
    throw InputError("bot teacher: joint_rad_per_handle_rad must be a positive number");
  }
}

void BotHipTeacher::reset(std::uint64_t seed) {
  hands_.reset(hand_seed(seed));
  lean_trim_.reset();
  last_time_s_ = 0.0;
  started_ = false;
  wanted_ = {};
}

HipCorrection BotHipTeacher::correct(const Observation& seen, double time_s) {
  const bool first = !started_;
  const double dt_s = first ? 0.0 : std::max(0.0, time_s - last_time_s_);
  started_ = true;
  last_time_s_ = time_s;
  double roll_rad = 0.0, pitch_rad = 0.0;
  if (const auto lean =
          lean_trim_.update(seen.torso_roll_rad, seen.torso_pitch_rad, time_s, dt_s, first)) {
    roll_rad = options_.lean_roll_joint_gain * (*lean)[0];
    pitch_rad = options_.lean_pitch_joint_gain * (*lean)[1];
  }
  wanted_ = seen.fallen ? HipCorrection{} : HipCorrection{roll_rad, pitch_rad, roll_rad, pitch_rad};
  // Nunchuk roll, pitch → left hip roll, pitch; Wiimote roll, pitch → right hip roll, pitch. The
  // hands move any four axes alike; HandleAngles' four slots hold these, in HipCorrection's order.
  const double k = options_.joint_rad_per_handle_rad;
  std::array<double, 4> handles = wanted_.as_array();
  for (double& a : handles) a /= k;
  std::array<double, 4> held = hands_.move(HandleAngles::from_array(handles), time_s).as_array();
  for (double& a : held) a *= k;
  return HipCorrection::from_array(held);
}

std::vector<std::pair<std::string, double>> BotHipTeacher::parameters() const {
  return named_parameters(options_, kJoints);
}

void set_bot_teacher_option(BotTeacherOptions& options, const std::string& name, double value) {
  for (const NamedOption& o : kOptions) {
    if (name == o.name) {
      o.field(options) = value;
      return;
    }
  }
  std::string known;
  for (const NamedOption& o : kOptions) known += std::string(known.empty() ? "" : ", ") + o.name;
  throw InputError("bot teacher: no option '" + name + "' (the options: " + known + ")");
}

std::optional<WalkingTilt> know_walk(BotTeacherOptions& options, const SeenExecution& watched) {
  const std::optional<WalkingTilt> tilt = watched.walking_tilt();
  if (tilt) {
    if (std::isnan(options.lean_reference_roll_rad)) {
      options.lean_reference_roll_rad = tilt->roll_rad;
    }
    if (std::isnan(options.lean_reference_pitch_rad)) {
      options.lean_reference_pitch_rad = tilt->pitch_rad;
    }
  }
  return tilt;
}

std::vector<std::string> bot_teacher_option_names() {
  std::vector<std::string> names;
  for (const NamedOption& o : kOptions) names.emplace_back(o.name);
  return names;
}

}  // namespace gaitcoach::teacher
