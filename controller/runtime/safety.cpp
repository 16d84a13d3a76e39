#include "controller/runtime/safety.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

// Only a lock-free atomic may be touched from a signal handler.
static_assert(std::atomic<bool>::is_always_lock_free);
std::atomic<bool> g_stop_signal{false};

void on_stop_signal(int) {
  g_stop_signal.store(true, std::memory_order_relaxed);
}

std::string number(double value, int decimals) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// RHipYawPitch is one motor with LHipYawPitch; it never has a value of its own.
void couple_hip_yaw_pitch(JointCommand& command) {
  command.position_rad[RHipYawPitch] = command.position_rad[LHipYawPitch];
  command.stiffness[RHipYawPitch] = command.stiffness[LHipYawPitch];
}

int cycles_for(double duration_s, double cycle_s) {
  // The epsilon keeps 1.0 / 0.02 at 50 cycles despite rounding; never fewer than one cycle.
  return std::max(1, static_cast<int>(std::ceil(duration_s / cycle_s - 1e-9)));
}

std::optional<SafetyFault> frame_fault(const SensorFrame& frame, const SafetyConfig& config) {
  auto fault = [&](SafetyReason reason, std::string text) {
    return SafetyFault{reason, std::move(text), frame.time_s};
  };
  switch (frame.status) {
    case FrameStatus::kOk:
      break;
    case FrameStatus::kLost:
      return fault(SafetyReason::kSensorLost, "sensor stream lost");
    case FrameStatus::kMalformed:
      return fault(SafetyReason::kSensorMalformed, "malformed sensor frame");
    case FrameStatus::kBatteryCritical:
      return fault(SafetyReason::kBatteryCritical, "battery critical (reported by the robot)");
    default:
      return fault(SafetyReason::kSensorMalformed, "malformed sensor frame: unknown status");
  }
  auto non_finite = [&](std::string_view what, double value) {
    return fault(SafetyReason::kSensorMalformed,
                 "malformed sensor frame: " + std::string(what) + " = " + number(value, 2));
  };
  if (!std::isfinite(frame.time_s)) return non_finite("time_s", frame.time_s);
  if (!std::isfinite(frame.torso_angle_rad[0]))
    return non_finite("AngleX", frame.torso_angle_rad[0]);
  if (!std::isfinite(frame.torso_angle_rad[1]))
    return non_finite("AngleY", frame.torso_angle_rad[1]);
  if (!std::isfinite(frame.battery_charge))
    return non_finite("battery_charge", frame.battery_charge);
  for (const JointInfo& info : joint_table()) {
    const double q = frame.joint_position_rad[info.joint];
    if (!std::isfinite(q)) return non_finite(std::string(info.name) + " position", q);
  }
  if (frame.battery_charge < config.min_battery_charge) {
    return fault(SafetyReason::kBatteryLow, "battery low: charge " +
                                                number(frame.battery_charge, 2) + " below " +
                                                number(config.min_battery_charge, 2));
  }
  const char* axis_names[2] = {"AngleX", "AngleY"};
  const SafetyReason axis_reasons[2] = {SafetyReason::kFallRoll, SafetyReason::kFallPitch};
  for (int axis = 0; axis < 2; ++axis) {
    const double angle_rad = frame.torso_angle_rad[axis];
    if (std::abs(angle_rad) > config.fall_angle_rad) {
      const double bound_rad = std::copysign(config.fall_angle_rad, angle_rad);
      return fault(axis_reasons[axis], "fall detected: " + std::string(axis_names[axis]) + " = " +
                                           number(angle_rad, 2) + " rad beyond " +
                                           number(bound_rad, 2));
    }
  }
  return std::nullopt;
}

std::optional<std::string> non_finite_command(const JointCommand& command) {
  for (const JointInfo& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;  // ignored, so its value cannot hurt
    const double q = command.position_rad[info.joint];
    const double k = command.stiffness[info.joint];
    if (!std::isfinite(q)) {
      return "non-finite command: " + std::string(info.name) + " position = " + number(q, 2);
    }
    if (!std::isfinite(k)) {
      return "non-finite command: " + std::string(info.name) + " stiffness = " + number(k, 2);
    }
  }
  return std::nullopt;
}

}  // namespace

std::string_view to_string(SafetyState state) {
  switch (state) {
    case SafetyState::kRampingUp:
      return "ramping up";
    case SafetyState::kActive:
      return "active";
    case SafetyState::kRampingDown:
      return "ramping down";
    case SafetyState::kSafe:
      return "safe";
    case SafetyState::kStopped:
      return "stopped";
  }
  return "unknown";
}

std::string_view to_string(SafetyReason reason) {
  switch (reason) {
    case SafetyReason::kNone:
      return "none";
    case SafetyReason::kFallRoll:
      return "fall (roll)";
    case SafetyReason::kFallPitch:
      return "fall (pitch)";
    case SafetyReason::kSensorLost:
      return "sensor stream lost";
    case SafetyReason::kSensorMalformed:
      return "malformed sensor frame";
    case SafetyReason::kFramesMissing:
      return "sensor frames missing";
    case SafetyReason::kBatteryCritical:
      return "battery critical";
    case SafetyReason::kBatteryLow:
      return "battery low";
    case SafetyReason::kNonFiniteCommand:
      return "non-finite command";
  }
  return "unknown";
}

JointArray<double> crouch_posture() {
  JointArray<double> q{};
  for (Joint hip : {LHipPitch, RHipPitch}) q[hip] = -0.9;
  for (Joint knee : {LKneePitch, RKneePitch}) q[knee] = 2.0;
  for (Joint ankle : {LAnklePitch, RAnklePitch}) q[ankle] = -1.1;
  q[LShoulderPitch] = q[RShoulderPitch] = 1.4;
  q[LShoulderRoll] = 0.15;
  q[RShoulderRoll] = -0.15;
  q[LElbowYaw] = -1.2;
  q[RElbowYaw] = 1.2;
  q[LElbowRoll] = -0.5;
  q[RElbowRoll] = 0.5;
  return q;
}

void validate(const SafetyConfig& config) {
  auto fail = [](const std::string& what) { throw InputError("safety config: " + what + "."); };
  if (!(config.ramp_up_s >= 1.0) || !std::isfinite(config.ramp_up_s)) {
    fail("ramp_up_s = " + number(config.ramp_up_s, 3) + " must be at least 1 s");
  }
  if (!(config.ramp_down_s >= 1.0) || !std::isfinite(config.ramp_down_s)) {
    fail("ramp_down_s = " + number(config.ramp_down_s, 3) + " must be at least 1 s");
  }
  if (!(config.safe_stiffness >= 0.0 && config.safe_stiffness <= 1.0)) {
    fail("safe_stiffness = " + number(config.safe_stiffness, 3) + " must be within 0..1");
  }
  if (!(config.fall_angle_rad > 0.0) || !std::isfinite(config.fall_angle_rad)) {
    fail("fall_angle_rad = " + number(config.fall_angle_rad, 3) + " must be positive");
  }
  if (config.max_missing_frames < 1) {
    fail("max_missing_frames = " + std::to_string(config.max_missing_frames) +
         " must be at least 1");
  }
  if (!(config.min_battery_charge >= 0.0 && config.min_battery_charge <= 1.0)) {
    fail("min_battery_charge = " + number(config.min_battery_charge, 3) + " must be within 0..1");
  }
  if (!(config.posture_speed_fraction > 0.0 && config.posture_speed_fraction <= 1.0)) {
    fail("posture_speed_fraction = " + number(config.posture_speed_fraction, 3) +
         " must be within (0, 1]");
  }
  for (const JointInfo& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;
    const double q = config.protective_posture_rad[info.joint];
    if (!(q >= info.lower_rad && q <= info.upper_rad)) {
      fail("protective_posture_rad " + std::string(info.name) + " = " + number(q, 3) +
           " is outside the joint limits [" + number(info.lower_rad, 3) + ", " +
           number(info.upper_rad, 3) + "]");
    }
  }
}

void install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  // SA_RESTART: the ramp-down needs the robot's stream, so a blocked read must not fail with
  // EINTR. SA_RESETHAND: a second signal takes the default action, an exit if the loop is stuck.
  action.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stop_signal_received() {
  return g_stop_signal.load(std::memory_order_relaxed);
}

void clear_stop_signal() {
  g_stop_signal.store(false, std::memory_order_relaxed);
}

SafeRobot::SafeRobot(RobotInterface& robot, const SafetyConfig& config)
    : robot_(robot), config_(config) {
  validate(config_);
  config_.protective_posture_rad[RHipYawPitch] = config_.protective_posture_rad[LHipYawPitch];
  cycle_s_ = robot_.cycle_s();
  if (!(cycle_s_ > 0.0) || !std::isfinite(cycle_s_)) {
    throw InputError("safety layer: the robot's cycle_s() = " + number(cycle_s_, 4) +
                     " must be a positive number of seconds.");
  }
  ramp_up_cycles_ = cycles_for(config_.ramp_up_s, cycle_s_);
  ramp_down_cycles_ = cycles_for(config_.ramp_down_s, cycle_s_);
  forwarded_.position_rad = config_.protective_posture_rad;
}

double SafeRobot::cycle_s() const {
  return cycle_s_;
}

void SafeRobot::request_stop() {
  stop_requested_.store(true);
}

void SafeRobot::poll_stop() {
  if (!stop_requested_.load() && !stop_signal_received()) return;
  if (state_ == SafetyState::kRampingUp || state_ == SafetyState::kActive ||
      state_ == SafetyState::kSafe) {
    begin_ramp_down();
  }
}

void SafeRobot::begin_ramp_down() {
  ramp_down_from_ = forwarded_.stiffness;
  ramp_down_tick_ = 0;
  const bool limp = std::all_of(ramp_down_from_.begin(), ramp_down_from_.end(),
                                [](double k) { return k <= 0.0; });
  state_ = limp ? SafetyState::kStopped : SafetyState::kRampingDown;
}

void SafeRobot::enter_fault(SafetyReason reason, std::string text) {
  if (fault_.reason != SafetyReason::kNone) return;  // the first cause is the one to report
  fault_ = SafetyFault{reason, std::move(text), last_frame_.time_s};
  if (state_ == SafetyState::kRampingUp || state_ == SafetyState::kActive) {
    const double scale = state_ == SafetyState::kActive
                             ? 1.0
                             : std::min(1.0, static_cast<double>(ramp_up_tick_) / ramp_up_cycles_);
    // Never stiffen a robot because it faulted: one still limp at start stays limp.
    safe_stiffness_ = std::min(config_.safe_stiffness, scale);
    hold_on_fault_ = reason == SafetyReason::kNonFiniteCommand;
    state_ = SafetyState::kSafe;
  }
}

SensorFrame SafeRobot::read() {
  SensorFrame frame = robot_.read();
  read_once_ = true;
  last_frame_ = frame;
  poll_stop();
  if (std::optional<SafetyFault> bad = frame_fault(frame, config_)) {
    enter_fault(bad->reason, std::move(bad->text));
    return frame;
  }

  // A frame clock that jumps by several cycles, or stands still, means frames went missing.
  if (last_good_time_s_) {
    const double gap_s = frame.time_s - *last_good_time_s_;
    double missing = 0.0;
    std::string text;
    if (gap_s <= 0.0) {
      missing = ++stale_frames_;
      text = std::to_string(stale_frames_) +
             " consecutive sensor frames missing: the frame time stood still at " +
             number(frame.time_s, 3) + " s";
    } else {
      stale_frames_ = 0;
      missing = std::floor(gap_s / cycle_s_ + 0.5) - 1.0;
      text = number(missing, 0) + " consecutive sensor frames missing: " + number(gap_s, 3) +
             " s after the frame at " + number(*last_good_time_s_, 3) + " s";
      last_good_time_s_ = frame.time_s;
    }
    if (missing >= config_.max_missing_frames) {
      enter_fault(SafetyReason::kFramesMissing, std::move(text));
      return frame;
    }
  } else {
    last_good_time_s_ = frame.time_s;
  }

  if (!posture_known_) {
    for (const JointInfo& info : joint_table()) {
      forwarded_.position_rad[info.joint] =
          clamp_to_limits(info.joint, frame.joint_position_rad[info.joint]);
    }
    couple_hip_yaw_pitch(forwarded_);
    posture_known_ = true;
  }
  return frame;
}

void SafeRobot::follow(const JointCommand& command, double stiffness_scale) {
  for (const JointInfo& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;
    const double step_rad = info.urdf_velocity_radps * cycle_s_;
    const double target_rad = clamp_to_limits(info.joint, command.position_rad[info.joint]);
    double& q = forwarded_.position_rad[info.joint];
    q = clamp_to_limits(info.joint, q + std::clamp(target_rad - q, -step_rad, step_rad));
    forwarded_.stiffness[info.joint] =
        stiffness_scale * std::clamp(command.stiffness[info.joint], 0.0, 1.0);
  }
}

void SafeRobot::move_toward(const JointArray<double>& target_rad, double speed_fraction) {
  // All joints move on one straight line in joint space, at the pace of the joint that would
  // otherwise break its velocity limit: hip, knee and ankle then stay in proportion and the
  // torso does not pitch on the way down.
  double fraction = 1.0;
  for (const JointInfo& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;
    const double delta_rad = std::abs(target_rad[info.joint] - forwarded_.position_rad[info.joint]);
    const double step_rad = info.urdf_velocity_radps * cycle_s_ * speed_fraction;
    if (delta_rad > step_rad) fraction = std::min(fraction, step_rad / delta_rad);
  }
  for (const JointInfo& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;
    double& q = forwarded_.position_rad[info.joint];
    q = fraction >= 1.0 ? target_rad[info.joint]
                        : clamp_to_limits(info.joint, q + fraction * (target_rad[info.joint] - q));
  }
}

void SafeRobot::write(const JointCommand& command) {
  if (!read_once_) {
    throw std::logic_error("SafeRobot::write() called before the first read().");
  }
  poll_stop();

  if (state_ == SafetyState::kRampingUp || state_ == SafetyState::kActive) {
    if (std::optional<std::string> bad = non_finite_command(command)) {
      enter_fault(SafetyReason::kNonFiniteCommand, std::move(*bad));
    } else {
      const double scale = std::min(1.0, static_cast<double>(ramp_up_tick_) / ramp_up_cycles_);
      follow(command, scale);
      if (ramp_up_tick_ >= ramp_up_cycles_) {
        state_ = SafetyState::kActive;
      } else {
        ++ramp_up_tick_;
      }
    }
  }

  // A cycle whose read found the stream lost is no cycle of the robot's: what is written now may
  // never reach it, so the posture holds, and the next command it does get is within one cycle's
  // step of the last (a moving crouch over unsent cycles arrived as one jump; test_lola_faults).
  const bool crouch = posture_known_ && !hold_on_fault_ && last_frame_.status != FrameStatus::kLost;
  switch (state_) {
    case SafetyState::kRampingUp:
    case SafetyState::kActive:
      break;
    case SafetyState::kSafe:
      if (crouch) move_toward(config_.protective_posture_rad, config_.posture_speed_fraction);
      forwarded_.stiffness.fill(posture_known_ ? safe_stiffness_ : 0.0);
      break;
    case SafetyState::kRampingDown: {
      if (crouch) move_toward(config_.protective_posture_rad, config_.posture_speed_fraction);
      ++ramp_down_tick_;
      const double remaining =
          static_cast<double>(ramp_down_cycles_ - ramp_down_tick_) / ramp_down_cycles_;
      const double ceiling = fault_.reason == SafetyReason::kNone ? 1.0 : config_.safe_stiffness;
      for (int j = 0; j < kJointCount; ++j) {
        forwarded_.stiffness[j] = std::min(ceiling, ramp_down_from_[j] * remaining);
      }
      if (ramp_down_tick_ >= ramp_down_cycles_) state_ = SafetyState::kStopped;
      break;
    }
    case SafetyState::kStopped:
      forwarded_.stiffness.fill(0.0);
      break;
  }
  couple_hip_yaw_pitch(forwarded_);
  robot_.write(forwarded_);
}

bool SafeRobot::reset() {
  poll_stop();
  if (state_ != SafetyState::kSafe) return false;
  if (frame_fault(last_frame_, config_)) return false;
  fault_ = SafetyFault{};
  hold_on_fault_ = false;
  // The robot sagged at low stiffness: start again from where it is, not from where it was told.
  for (const JointInfo& info : joint_table()) {
    forwarded_.position_rad[info.joint] =
        clamp_to_limits(info.joint, last_frame_.joint_position_rad[info.joint]);
  }
  couple_hip_yaw_pitch(forwarded_);
  posture_known_ = true;
  last_good_time_s_ = last_frame_.time_s;
  stale_frames_ = 0;
  ramp_up_tick_ = static_cast<int>(std::floor(safe_stiffness_ * ramp_up_cycles_));
  state_ = SafetyState::kRampingUp;
  return true;
}

}  // namespace gaitcoach::controller
