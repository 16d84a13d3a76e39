#pragma once

#include <functional>
#include <vector>

#include "controller/cycle/policy.hpp"
#include "controller/uses.hpp"
#include "robot/observation.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// One control cycle as the trial loop ran it: what the stop rule and the observers are shown.
struct LoopCycle {
  long index = 0;     // control cycles since the trial began, from 0
  SensorFrame frame;  // what read() returned
  // observe() right after the read, on a watched robot (run_watched_trial_loop); null otherwise.
  const Observation* seen = nullptr;
  JointCommand command;  // the controller's command; zero on a cycle that ended before the step
  bool written = false;  // false on the cycle that ended the trial before its write
};

// When a trial ends: a fall, the end of the course, a number of cycles, a walk engine back to
// standing, the teacher's request, the safety layer's ramp-down done. The loop asks at the four
// places of a control cycle where a trial can end; true ends it there. A rule may act on what it
// watches over when it answers (ask an engine to stop, start a ramp-down): the loop does not
// know of it.
class StopRule {
 public:
  virtual ~StopRule() = default;
  // Before the read: the cycle is not run at all.
  virtual bool stop_before_read(long index) {
    (void)index;
    return false;
  }
  // After the read (and the observation): the controller is not asked.
  virtual bool stop_after_read(const LoopCycle& cycle) {
    (void)cycle;
    return false;
  }
  // After the controller's step: its command is not written.
  virtual bool stop_before_write(const LoopCycle& cycle) {
    (void)cycle;
    return false;
  }
  // After the write: the cycle is complete, and the last.
  virtual bool stop_after_write(const LoopCycle& cycle) {
    (void)cycle;
    return false;
  }
};

// A trial of a fixed number of control cycles.
class StopAfterCycles : public StopRule {
 public:
  explicit StopAfterCycles(long cycles) : cycles_(cycles) {}
  bool stop_before_read(long index) override { return index >= cycles_; }

 private:
  long cycles_;
};

// Sees every cycle the loop read, after the stop rule has been asked: each written one, and the
// one that ended the trial before its write (LoopCycle::written false). Recordings, measures,
// a person's view.
using CycleObserver = std::function<void(const LoopCycle&)>;

// The one trial loop, ros2_control's read -> update -> write: every control cycle reads the
// robot's frame, asks the controller for the frame's command and writes it; `stop` is asked at
// each place where the trial can end, and the observers, in their order, are shown the cycle
// last. Every trial runs through it: an evaluation's, a walk engine's recording, a
// demonstration's run, the real robot's run behind the safety layer, standing. Returns the
// number of commands written.
long run_trial_loop(RobotInterface& robot, CycleController& controller, StopRule& stop,
                    const std::vector<CycleObserver>& observers = {});
// The same on a robot that can be watched: observe() after every read, shown as LoopCycle::seen.
long run_watched_trial_loop(ObservedRobot& robot, CycleController& controller, StopRule& stop,
                            const std::vector<CycleObserver>& observers = {});

}  // namespace gaitcoach::controller
