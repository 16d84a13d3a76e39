#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "controller/cycle/policy.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/uses.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// Why a run stopped walking. Every end ramps stiffness down before run_policy returns.
enum class RunEnd : std::uint8_t {
  kDuration,     // RunOptions::seconds of robot time walked
  kSafeState,    // the safety layer found a fault (RunSummary::fault says which)
  kStopSignal,   // SIGINT or SIGTERM (install_stop_signal_handlers)
  kStopRequest,  // RunOptions::stop was set
};
std::string_view to_string(RunEnd end);

struct RunOptions {
  // Robot time to walk (control cycles x the robot's period, never the wall clock); 0 walks
  // until a stop signal, a stop request or a fault.
  double seconds = 0.0;
  SafetyConfig safety;
  // Called after every cycle's read, before the controller computes: what the robot should show
  // (a LoLA robot's LEDs through lola_led_state). Empty for a robot that shows nothing.
  std::function<void(SafetyState, SafetyReason)> show_state;
  // Called after every cycle's write with its record, e.g. for the trajectory file
  // (TrialCsv::kRun): the command is what the safety layer passed to the robot, `safety` its
  // state after the write. May be empty.
  std::function<void(const TrialRecord&)> record;
  // Another thread sets it to stop the run as SIGINT would. May be null.
  const std::atomic<bool>* stop = nullptr;
};

struct RunSummary {
  RunEnd end = RunEnd::kDuration;
  double cycle_s = 0.0;  // the robot's control period
  // Cycles before the ramp-down, the one that found a fault included; then the ramp-down's.
  long walk_cycles = 0;
  long stop_cycles = 0;
  // The fault that ended the run (kSafeState), or one found while ramping down; reason kNone
  // otherwise.
  SafetyFault fault;

  double walked_s() const { return static_cast<double>(walk_cycles) * cycle_s; }
  double stop_s() const { return static_cast<double>(stop_cycles) * cycle_s; }
  // One line: why the run stopped and after how long.
  std::string why() const;
};

// Runs the policy on the robot through a SafeRobot until the end comes (RunEnd), then ramps
// stiffness down to 0 (SafetyConfig::ramp_down_s, >= 1 s) and returns. While stiffness ramps up
// (SafetyConfig::ramp_up_s, >= 1 s) the robot holds the posture of the first frame; then the
// policy's controller plays. The control rate is the robot's cycle_s(): the controller is
// started for it, and plays the walk cycle at the cycle's own timing (CyclePlayer). `seconds`
// counts from the first cycle, the ramp-up included. A fault is held in the safe state for the
// cycle that found it, then ramped down from the safe stiffness. The stop signal flag is polled,
// not installed: the caller installs the handlers. Throws InputError for a negative or non-finite
// `seconds` or an invalid safety configuration.
RunSummary run_policy(RobotInterface& robot, const WalkPolicy& policy, const RunOptions& options);

}  // namespace gaitcoach::controller
