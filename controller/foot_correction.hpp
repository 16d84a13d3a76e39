#pragma once

#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"
#include "robot/joints.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach {

// Section 2.5 of the RoboCup paper: forward kinematics of the commanded legs, the feet moved by
// the correction, inverse kinematics back to joint commands (HipYawPitch held at its commanded
// value, the papers' simplification). Joints other than the legs pass through unchanged.
// Targets beyond the legs' reach are met as closely as the joint limits allow.
JointArray<double> apply_foot_correction(const NaoKinematics& kinematics,
                                         const JointArray<double>& joints,
                                         const FootCorrection& correction);

// The AAMAS paper's joint corrections: the offsets added to the hip roll and hip pitch
// commands, the results clamped to those joints' limits. Other joints pass through unchanged.
JointArray<double> apply_hip_correction(const JointArray<double>& joints,
                                        const HipCorrection& correction);

}  // namespace gaitcoach
