#include "robot/hip_correction.hpp"

#include <algorithm>
#include <utility>

namespace gaitcoach::robot {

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

}  // namespace gaitcoach::robot
