#include "controller/runtime/run_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "controller/loop/trial_loop.hpp"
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

namespace {

// The run's end, decided with the safety layer: before each read, a stop signal, a stop request
// or the walking time starts the ramp-down; after each write, a fault found by the safety layer
// does (one write at the safe stiffness first); the trial ends once the ramp-down is done.
// Counts the cycles before and during the ramp-down.
class RunStop : public StopRule {
 public:
  RunStop(SafeRobot& safe, const RunOptions& options, long walk_limit, RunSummary& summary)
      : safe_(safe), options_(options), walk_limit_(walk_limit), summary_(summary) {}

  bool stop_before_read(long) override {
    if (safe_.finished()) return true;
    // Decided before the read, so that the safety layer starts ramping down in this cycle.
    if (!end) {
      if (stop_signal_received()) {
        end = RunEnd::kStopSignal;
      } else if (options_.stop != nullptr && options_.stop->load()) {
        end = RunEnd::kStopRequest;
      } else if (walk_limit_ > 0 && summary_.walk_cycles >= walk_limit_) {
        end = RunEnd::kDuration;
      }
      if (end) safe_.request_stop();
    }
    return false;
  }
  bool stop_after_read(const LoopCycle&) override {
    if (options_.show_state) options_.show_state(safe_.state(), safe_.fault().reason);
    return false;
  }
  bool stop_after_write(const LoopCycle&) override {
    const bool stopping =
        safe_.state() == SafetyState::kRampingDown || safe_.state() == SafetyState::kStopped;
    if (stopping) {
      ++summary_.stop_cycles;
      // The safety layer polls the stop signal itself and may have started in this very write.
      if (!end) end = RunEnd::kStopSignal;
    } else {
      ++summary_.walk_cycles;
    }
    if (!end && safe_.state() == SafetyState::kSafe) {
      // One write at the safe stiffness first: the ramp-down then starts from it.
      end = RunEnd::kSafeState;
      safe_.request_stop();
    }
    return false;
  }

  std::optional<RunEnd> end;

 private:
  SafeRobot& safe_;
  const RunOptions& options_;
  long walk_limit_;
  RunSummary& summary_;
};

// The policy's controller as the safety layer lets it play. While stiffness ramps up the robot
// keeps the posture it was found in: a Nao that moves before its joints are stiff enough to
// carry it sinks and tips over (a crouch stood up at half stiffness falls backwards). The
// controller starts, and plays its cycle from the start, once the ramp is complete. Outside these
// states the safety layer ignores commands, and the controller is not asked for one it would
// not get: the last command stands.
class SafetyGatedController : public CycleController {
 public:
  SafetyGatedController(CycleController& inner, const SafeRobot& safe,
                        const std::optional<RunEnd>& end)
      : inner_(inner), safe_(safe), end_(end) {}

  JointCommand step(const SensorFrame& frame) override {
    if (!hold_) {
      hold_ = JointCommand{};
      hold_->position_rad = frame.joint_position_rad;
      hold_->stiffness.fill(1.0);
    }
    if (!end_ && safe_.state() == SafetyState::kRampingUp) {
      command_ = *hold_;
    } else if (!end_ && safe_.state() == SafetyState::kActive) {
      command_ = inner_.step(frame);
    }
    return command_;
  }
  int cycle_position() const override { return inner_.cycle_position(); }

 private:
  CycleController& inner_;
  const SafeRobot& safe_;
  const std::optional<RunEnd>& end_;
  std::optional<JointCommand> hold_;
  JointCommand command_;
};

}  // namespace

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
  RunStop stop(safe, options, walk_limit, summary);
  SafetyGatedController gated(*controller, safe, stop.end);
  TrialRecorder recorder(gated);
  std::vector<CycleObserver> observers;
  if (options.record) {
    observers.push_back([&](const LoopCycle& c) {
      TrialRecord r = recorder.record(c);
      r.command = safe.last_forwarded();
      r.safety = safe.state();
      options.record(r);
    });
  }
  run_trial_loop(safe, gated, stop, observers);
  summary.end = stop.end.value_or(RunEnd::kStopRequest);
  summary.fault = safe.fault();
  return summary;
}

}  // namespace gaitcoach::controller
