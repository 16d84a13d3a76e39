#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "controller/uses.hpp"
#include "robot/joints.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// Where the safety layer is in its life. A client shows kActive green, kSafe red.
enum class SafetyState : std::uint8_t {
  kRampingUp,    // stiffness rising from 0; commands followed
  kActive,       // full stiffness; commands followed
  kRampingDown,  // a stop was requested: stiffness falling to 0, robot sitting down
  kSafe,         // a fault: low stiffness, protective posture; latched until reset()
  kStopped,      // ramp-down complete: stiffness 0, the caller may exit
};

enum class SafetyReason : std::uint8_t {
  kNone,
  kFallRoll,          // |AngleX| beyond the fall angle
  kFallPitch,         // |AngleY| beyond the fall angle
  kSensorLost,        // FrameStatus::kLost
  kSensorMalformed,   // FrameStatus::kMalformed, or a non-finite value the layer relies on
  kFramesMissing,     // the frame clock jumped or stood still for several cycles
  kBatteryCritical,   // FrameStatus::kBatteryCritical
  kBatteryLow,        // battery_charge below SafetyConfig::min_battery_charge
  kNonFiniteCommand,  // NaN or infinity in the controller's command
};

std::string_view to_string(SafetyState state);
std::string_view to_string(SafetyReason reason);

struct SafetyFault {
  SafetyReason reason = SafetyReason::kNone;
  std::string text;     // e.g. "fall detected: AngleY = 0.81 rad beyond 0.70"
  double time_s = 0.0;  // time_s of the last frame read when the fault was found
};

// A crouch with the torso upright (hip + knee + ankle pitch = 0) and the arms at the sides: low
// centre of mass, joints away from their limits, the posture a falling or stopping Nao takes.
JointArray<double> crouch_posture();

struct SafetyConfig {
  double ramp_up_s = 1.0;           // stiffness 0 -> 1 at start; >= 1 s
  double ramp_down_s = 1.0;         // stiffness -> 0 after request_stop(); >= 1 s
  double safe_stiffness = 0.1;      // ceiling on stiffness in the safe state, 0..1
  double fall_angle_rad = 0.7;      // |AngleX| or |AngleY| beyond this is a fall (about 40 deg)
  int max_missing_frames = 3;       // this many consecutive missing frames is a fault; >= 1
  double min_battery_charge = 0.1;  // below this charge (0..1) is a fault; 0 disables
  // Fraction of the joint velocity limits used to move to the protective posture, (0, 1].
  double posture_speed_fraction = 1.0;
  // The posture held in the safe state and taken during ramp-down; within the joint limits.
  // RHipYawPitch is ignored (it follows LHipYawPitch).
  JointArray<double> protective_posture_rad = crouch_posture();
};

// Throws InputError naming the first bad field.
void validate(const SafetyConfig& config);

// SIGINT/SIGTERM -> a process-wide stop flag that every SafeRobot polls each cycle. The handler
// only stores to a lock-free atomic (async-signal-safe) and is installed with SA_RESETHAND, so a
// second Ctrl-C ends a process whose loop no longer runs.
void install_stop_signal_handlers();
bool stop_signal_received();
void clear_stop_signal();

// The decorator every controller talks through, on the simulation and on the real Nao alike.
// It wraps a RobotInterface (not owned; must outlive it) and, on every write():
//  - clamps positions to the joint limits and each cycle's change to urdf_velocity_radps x
//    cycle_s(); RHipYawPitch always gets LHipYawPitch's position and stiffness;
//  - scales stiffness by a linear ramp from 0 to 1 over ramp_up_s at start, and from its last
//    value to 0 over ramp_down_s after a stop request (moving to the protective posture);
//  - in the safe state ignores the command and moves to the protective posture (or holds the
//    last position after a non-finite command) at low stiffness.
// read() passes the frame through unchanged and checks it for the safe-state triggers, so the
// write() of the same cycle is already safe.
// The first read() must come before the first write(); positions start from the first trusted
// frame's measured posture.
class SafeRobot : public RobotInterface {
 public:
  explicit SafeRobot(RobotInterface& robot, const SafetyConfig& config = {});

  SensorFrame read() override;
  void write(const JointCommand& command) override;
  double cycle_s() const override;

  // Starts the ramp-down at the next read() or write(); safe to call from another thread.
  // Also triggered by the stop signal flag. A robot in the safe state ramps down from there.
  void request_stop();
  // True once the ramp-down has written stiffness 0: close the connection and exit.
  bool finished() const { return state_ == SafetyState::kStopped; }
  // Leaves the safe state (ramping stiffness up again from the safe level) if the last frame
  // read is trustworthy; returns whether it did. Does nothing outside the safe state.
  bool reset();

  SafetyState state() const { return state_; }
  // The fault that caused the safe state (reason kNone when there is none). A fault found while
  // ramping down is recorded too (and caps stiffness) but does not interrupt the ramp-down.
  const SafetyFault& fault() const { return fault_; }
  // The command last passed to the wrapped robot.
  const JointCommand& last_forwarded() const { return forwarded_; }
  const SafetyConfig& config() const { return config_; }

 private:
  std::optional<SafetyFault> check_frame(const SensorFrame& frame);
  void enter_fault(SafetyReason reason, std::string text);
  void begin_ramp_down();
  void poll_stop();
  void move_toward(const JointArray<double>& target_rad, double speed_fraction);
  void follow(const JointCommand& command, double stiffness_scale);

  RobotInterface& robot_;
  SafetyConfig config_;
  double cycle_s_ = 0.0;
  int ramp_up_cycles_ = 1;
  int ramp_down_cycles_ = 1;

  SafetyState state_ = SafetyState::kRampingUp;
  SafetyFault fault_;
  std::atomic<bool> stop_requested_{false};

  bool read_once_ = false;
  bool posture_known_ = false;  // forwarded_.position_rad holds a trusted posture
  JointCommand forwarded_{};
  SensorFrame last_frame_{};
  std::optional<double> last_good_time_s_;
  int stale_frames_ = 0;

  int ramp_up_tick_ = 0;                 // stiffness scale = tick / ramp_up_cycles_
  double safe_stiffness_ = 0.0;          // the ceiling in force after a fault
  bool hold_on_fault_ = false;           // hold the last posture instead of crouching
  JointArray<double> ramp_down_from_{};  // per-joint stiffness when the ramp-down began
  int ramp_down_tick_ = 0;
};

}  // namespace gaitcoach::controller
