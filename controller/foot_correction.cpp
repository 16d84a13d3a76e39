#include "controller/foot_correction.hpp"

#include <algorithm>

namespace gaitcoach {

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

JointArray<double> apply_hip_correction(const JointArray<double>& joints, const HipCorrection& c) {
  if (c.is_zero()) return joints;
  JointArray<double> out = joints;
  const std::pair<Joint, double> offsets[] = {{LHipRoll, c.left_roll_rad},
                                              {LHipPitch, c.left_pitch_rad},
                                              {RHipRoll, c.right_roll_rad},
                                              {RHipPitch, c.right_pitch_rad}};
  for (const auto& [joint, offset] : offsets) {
    const JointInfo& info = joint_info(joint);
    out[joint] = std::clamp(out[joint] + offset, info.lower_rad, info.upper_rad);
  }
  return out;
}

}  // namespace gaitcoach
