#include "controller/runtime/paced_robot.hpp"
#include "controller/uses.hpp"

#include <thread>

namespace gaitcoach::controller {

void WallClock::tick(double dt_s) {
  const auto now = Clock::now();
  if (!started_) {
    started_ = true;
    origin_ = now;
    origin_robot_s_ = robot_s_;
  }
  robot_s_ += dt_s;
  const auto due = origin_ + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(robot_s_ - origin_robot_s_));
  if (now - due > std::chrono::seconds(1)) {
    origin_ = now;
    origin_robot_s_ = robot_s_;
    return;
  }
  std::this_thread::sleep_until(due);
}

}  // namespace gaitcoach::controller
