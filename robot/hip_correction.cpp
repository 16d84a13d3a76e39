#include "robot/hip_correction.hpp"

#include <utility>

namespace gaitcoach::robot {

JointArray<double> apply_hip_correction(const JointArray<double>& joints, const HipCorrection& c) {
  if (c.is_zero()) return joints;
  JointArray<double> out = joints;
  const std::pair<Joint, double> offsets[] = {{LHipRoll, c.left_roll_rad},
                                              {LHipPitch, c.left_pitch_rad},
                                              {RHipRoll, c.right_roll_rad},
                                              {RHipPitch, c.right_pitch_rad}};
  for (const auto& [joint, offset] : offsets)
    out[joint] = clamp_to_limits(joint, out[joint] + offset);
  return out;
}

}  // namespace gaitcoach::robot
