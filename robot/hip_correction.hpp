#pragma once

#include <array>

#include "robot/joints.hpp"

namespace gaitcoach::robot {

// The AAMAS paper's corrections: angle offsets in radians added to the hip roll and hip pitch
// commands of each leg, as a teacher gives them with the handles (the Nunchuk bends the left
// half of the robot, the Wiimote the right). Plain data, shared by the controller and the
// teacher, as FootCorrection is for the RoboCup paper's foot displacements.
struct HipCorrection {
  double left_roll_rad = 0.0;
  double left_pitch_rad = 0.0;
  double right_roll_rad = 0.0;
  double right_pitch_rad = 0.0;
  bool is_zero() const {
    return left_roll_rad == 0 && left_pitch_rad == 0 && right_roll_rad == 0 && right_pitch_rad == 0;
  }
  std::array<double, 4> as_array() const {
    return {left_roll_rad, left_pitch_rad, right_roll_rad, right_pitch_rad};
  }
  static HipCorrection from_array(const std::array<double, 4>& a) {
    return {a[0], a[1], a[2], a[3]};
  }
};

// The AAMAS paper's joint corrections: the offsets added to the hip roll and hip pitch
// commands, the results clamped to those joints' limits. Other joints pass through unchanged.
JointArray<double> apply_hip_correction(const JointArray<double>& joints,
                                        const HipCorrection& correction);

}  // namespace gaitcoach::robot
