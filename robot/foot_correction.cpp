#include "robot/foot_correction.hpp"

namespace gaitcoach::robot {

JointArray<double> apply_foot_correction(const NaoKinematics& kinematics,
                                         const JointArray<double>& joints,
                                         const FootCorrection& c) {
  if (c.is_zero()) return joints;
  JointArray<double> out = joints;
  const double hyp = joints[LHipYawPitch];
  for (Side side : {Side::kLeft, Side::kRight}) {
    const LegAngles angles = read_leg_angles(joints, side);
    Eigen::Isometry3d sole = kinematics.leg_fk(side, angles);
    const bool left = side == Side::kLeft;
    sole.translation().x() += 1e-3 * (left ? c.left_x_mm : c.right_x_mm);
    sole.translation().y() += 1e-3 * (left ? c.left_y_mm : c.right_y_mm);
    const IkResult ik = kinematics.leg_ik(side, sole, IkMode::kFixedHipYawPitch, hyp);
    write_leg_angles(ik.angles, side, out);
  }
  out[LHipYawPitch] = out[RHipYawPitch] = hyp;
  return out;
}

}  // namespace gaitcoach::robot
