#include "controller/runtime/run_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f s", s);
  return buffer;
}

}  // namespace

std::string_view to_string(RunEnd end) {
  switch (end) {
    case RunEnd::kDuration:
      return "seconds elapsed";
    case RunEnd::kSafeState:
      return "safe state";
    case RunEnd::kStopSignal:
      return "stop signal";
    case RunEnd::kStopRequest:
      return "stop requested";
  }
  return "unknown";
}

std::string RunSummary::why() const {
  std::string text;
  switch (end) {
    case RunEnd::kDuration:
      text = seconds_text(walked_s()) + " elapsed";
      break;
    case RunEnd::kSafeState:
      text = "safe state after " + seconds_text(walked_s()) + ": " + fault.text;
      break;
    case RunEnd::kStopSignal:
      text = "stop signal (SIGINT or SIGTERM) after " + seconds_text(walked_s());
      break;
    case RunEnd::kStopRequest:
      text = "stop requested after " + seconds_text(walked_s());
      break;
  }
  text += "; stiffness ramped down to 0 over " + seconds_text(stop_s());
  if (end != RunEnd::kSafeState && fault.reason != SafetyReason::kNone) {
    text += " (fault while stopping: " + fault.text + ")";
  }
  return text;
}

RunSummary run_policy(RobotInterface& robot, const WalkPolicy& policy, const RunOptions& options) {
  if (!(options.seconds >= 0.0) || !std::isfinite(options.seconds)) {
    throw InputError("run: the walking time must be a finite number of seconds >= 0.");
  }
  SafeRobot safe(robot, options.safety);
  RunSummary summary;
  summary.cycle_s = safe.cycle_s();
  // The epsilon keeps 10 s at 12 ms at 834 cycles despite rounding: never less than asked.
  const long walk_limit =
      options.seconds > 0.0
          ? std::max(1L, static_cast<long>(std::ceil(options.seconds / summary.cycle_s - 1e-9)))
          : 0;
  const std::unique_ptr<CycleController> controller = policy.start(summary.cycle_s);

  std::optional<RunEnd> end;
  std::optional<JointCommand> hold;
  JointCommand command;
  for (long index = 0; !safe.finished(); ++index) {
    // Decided before the read, so that the safety layer starts ramping down in this cycle.
    if (!end) {
      if (stop_signal_received()) {
        end = RunEnd::kStopSignal;
      } else if (options.stop != nullptr && options.stop->load()) {
        end = RunEnd::kStopRequest;
      } else if (walk_limit > 0 && summary.walk_cycles >= walk_limit) {
        end = RunEnd::kDuration;
      }
      if (end) safe.request_stop();
    }

    const SensorFrame frame = safe.read();
    if (options.show_state) options.show_state(safe.state(), safe.fault().reason);
    if (!hold) {
      hold = JointCommand{};
      hold->position_rad = frame.joint_position_rad;
      hold->stiffness.fill(1.0);
    }
    // While stiffness ramps up the robot keeps the posture it was found in: a Nao that moves
    // before its joints are stiff enough to carry it sinks and tips over (a crouch stood up at
    // half stiffness falls backwards). The controller starts, and plays its cycle from the
    // start, once the ramp is complete. Outside these states the safety layer ignores
    // commands, and the controller is not asked for one it would not get.
    if (!end && safe.state() == SafetyState::kRampingUp) {
      command = *hold;
    } else if (!end && safe.state() == SafetyState::kActive) {
      command = controller->step(frame);
    }
    safe.write(command);

    const bool stopping =
        safe.state() == SafetyState::kRampingDown || safe.state() == SafetyState::kStopped;
    if (stopping) {
      ++summary.stop_cycles;
      // The safety layer polls the stop signal itself and may have started in this very write.
      if (!end) end = RunEnd::kStopSignal;
    } else {
      ++summary.walk_cycles;
    }
    if (!end && safe.state() == SafetyState::kSafe) {
      // One write at the safe stiffness first: the ramp-down then starts from it.
      end = RunEnd::kSafeState;
      safe.request_stop();
    }
    if (options.record) {
      const JointCommand& sent = safe.last_forwarded();
      RunCycle cycle;
      cycle.index = index;
      cycle.time_s = frame.time_s;
      cycle.state = safe.state();
      cycle.measured_rad = frame.joint_position_rad;
      cycle.commanded_rad = sent.position_rad;
      cycle.max_stiffness = *std::max_element(sent.stiffness.begin(), sent.stiffness.end());
      options.record(cycle);
    }
  }
  summary.end = end.value_or(RunEnd::kStopRequest);
  summary.fault = safe.fault();
  return summary;
}

}  // namespace gaitcoach::controller
