#pragma once

#include <array>

#include "robot/joints.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::robot {

// C = {C_X^left, C_Y^left, C_X^right, C_Y^right}: displacements of the feet along the torso's X
// and Y, in millimetres, as the teacher's Wiimote gives them and a learned policy returns them.
// Plain data, shared by the controller and the teacher.
struct FootCorrection {
  double left_x_mm = 0.0;
  double left_y_mm = 0.0;
  double right_x_mm = 0.0;
  double right_y_mm = 0.0;
  bool is_zero() const {
    return left_x_mm == 0 && left_y_mm == 0 && right_x_mm == 0 && right_y_mm == 0;
  }
  std::array<double, 4> as_array() const { return {left_x_mm, left_y_mm, right_x_mm, right_y_mm}; }
  static FootCorrection from_array(const std::array<double, 4>& a) {
    return {a[0], a[1], a[2], a[3]};
  }
};

// Section 2.5 of the RoboCup paper: forward kinematics of the commanded legs, the feet moved by
// the correction, inverse kinematics back to joint commands (HipYawPitch held at its commanded
// value, the papers' simplification). Joints other than the legs pass through unchanged.
// Targets beyond the legs' reach are met as closely as the joint limits allow.
JointArray<double> apply_foot_correction(const NaoKinematics& kinematics,
                                         const JointArray<double>& joints,
                                         const FootCorrection& correction);

}  // namespace gaitcoach::robot
