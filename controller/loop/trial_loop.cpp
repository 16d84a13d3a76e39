#include "controller/loop/trial_loop.hpp"

#include <optional>

#include "controller/uses.hpp"

namespace gaitcoach::controller {
namespace {

long run_loop(RobotInterface& robot, const ObservedRobot* watched, CycleController& controller,
              StopRule& stop, const std::vector<CycleObserver>& observers) {
  long written = 0;
  LoopCycle cycle;
  std::optional<Observation> seen;
  const auto show = [&] {
    for (const CycleObserver& observe : observers) observe(cycle);
  };
  for (long index = 0;; ++index) {
    if (stop.stop_before_read(index)) break;
    cycle.index = index;
    cycle.written = false;
    cycle.command = JointCommand{};
    cycle.frame = robot.read();
    if (watched != nullptr) {
      seen = watched->observe();
      cycle.seen = &*seen;
    }
    if (stop.stop_after_read(cycle)) {
      show();
      break;
    }
    cycle.command = controller.step(cycle.frame);
    if (stop.stop_before_write(cycle)) {
      show();
      break;
    }
    robot.write(cycle.command);
    cycle.written = true;
    ++written;
    const bool last = stop.stop_after_write(cycle);
    show();
    if (last) break;
  }
  return written;
}

}  // namespace

long run_trial_loop(RobotInterface& robot, CycleController& controller, StopRule& stop,
                    const std::vector<CycleObserver>& observers) {
  return run_loop(robot, nullptr, controller, stop, observers);
}

long run_watched_trial_loop(ObservedRobot& robot, CycleController& controller, StopRule& stop,
                            const std::vector<CycleObserver>& observers) {
  return run_loop(robot, &robot, controller, stop, observers);
}

}  // namespace gaitcoach::controller
