#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sim/simulated_robot.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The torso's roll, pitch and yaw (ZYX Euler angles) from its world pose, and the fall rule: the
// torso tilted past fall_tilt_rad from upright or lower than fall_height_m. Shared by both physics
// engines, so that a fall means the same in each.
inline void set_torso_attitude(GroundTruth& g, const Eigen::Isometry3d& torso_world,
                               double fall_tilt_rad, double fall_height_m) {
  const Eigen::Matrix3d& r = torso_world.linear();
  g.torso_roll_rad = std::atan2(r(2, 1), r(2, 2));
  g.torso_pitch_rad = std::atan2(-r(2, 0), std::hypot(r(2, 1), r(2, 2)));
  g.torso_yaw_rad = std::atan2(r(1, 0), r(0, 0));
  const double tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
  g.fallen = tilt > fall_tilt_rad || torso_world.translation().z() < fall_height_m;
}

}  // namespace gaitcoach::sim
