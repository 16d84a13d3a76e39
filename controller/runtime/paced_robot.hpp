#pragma once

#include <chrono>
#include <memory>

#include "controller/uses.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// Keeps a simulation at wall-clock time for a person watching or teaching it. Each tick(dt) of
// robot time waits until as much time has passed on the wall clock since the first tick. A
// simulation that falls behind by more than a second is not rushed to catch up (the schedule
// restarts from now), so a stall never becomes a burst of fast cycles.
class WallClock {
 public:
  void tick(double dt_s);
  double robot_s() const { return robot_s_; }  // robot time ticked so far

 private:
  using Clock = std::chrono::steady_clock;
  bool started_ = false;
  Clock::time_point origin_;
  double robot_s_ = 0.0;
  double origin_robot_s_ = 0.0;
};

// A robot whose every read() first ticks `clock` by its control period; everything else passes
// through. Robots made one after another (a session's runs) share the clock, so the session,
// not each run, keeps to the wall clock.
class PacedRobot : public ObservedRobot {
 public:
  PacedRobot(std::unique_ptr<ObservedRobot> robot, WallClock& clock)
      : robot_(std::move(robot)), clock_(clock) {}

  SensorFrame read() override {
    clock_.tick(robot_->cycle_s());
    return robot_->read();
  }
  void write(const JointCommand& command) override { robot_->write(command); }
  double cycle_s() const override { return robot_->cycle_s(); }
  Observation observe() const override { return robot_->observe(); }

 private:
  std::unique_ptr<ObservedRobot> robot_;
  WallClock& clock_;
};

}  // namespace gaitcoach::controller
