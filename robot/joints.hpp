#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace gaitcoach::robot {

// The Nao H25's joints in NAOqi order. Every array of per-joint values in gaitcoach is indexed
// by this enum. RHipYawPitch is mechanically coupled to LHipYawPitch (one motor): it appears in
// the table so that models and recordings keep the official names, but it is never commanded
// on its own.
enum Joint : int {
  HeadYaw,
  HeadPitch,
  LShoulderPitch,
  LShoulderRoll,
  LElbowYaw,
  LElbowRoll,
  LWristYaw,
  LHand,
  LHipYawPitch,
  LHipRoll,
  LHipPitch,
  LKneePitch,
  LAnklePitch,
  LAnkleRoll,
  RHipYawPitch,
  RHipRoll,
  RHipPitch,
  RKneePitch,
  RAnklePitch,
  RAnkleRoll,
  RShoulderPitch,
  RShoulderRoll,
  RElbowYaw,
  RElbowRoll,
  RWristYaw,
  RHand,
};

inline constexpr int kJointCount = 26;
// LoLA's joint arrays have 25 entries: no RHipYawPitch, hands at the end.
inline constexpr int kLolaJointCount = 25;

template <typename T>
using JointArray = std::array<T, kJointCount>;

struct JointInfo {
  std::string_view name;
  Joint joint;
  int lola_index;  // -1 for RHipYawPitch, which LoLA does not carry
  double lower_rad;
  double upper_rad;
  double urdf_effort_nm;       // the V50 URDF's effort value
  double urdf_velocity_radps;  // the V50 URDF's velocity value
};

// The one joint table. Limits, efforts and velocities are the V50 URDF's (nao-facts.md).
const std::array<JointInfo, kJointCount>& joint_table();
const JointInfo& joint_info(Joint j);
std::string_view joint_name(Joint j);
std::optional<Joint> joint_by_name(std::string_view name);

// A position held within the joint's limits; every joint of `q` within its own.
double clamp_to_limits(Joint j, double position_rad);
JointArray<double> clamp_to_limits(JointArray<double> q);

// LoLA slot k -> our joint, and back.
Joint joint_from_lola(int lola_index);
std::optional<int> lola_from_joint(Joint j);

bool is_leg_joint(Joint j);
bool is_left(Joint j);
// The mirror joint on the other side (LHipRoll <-> RHipRoll); head joints map to themselves.
Joint mirror(Joint j);

// The papers' 12 "Joints": arm roll, hip roll, hip pitch, knee pitch, ankle pitch and ankle
// roll, left and right.
const std::array<Joint, 12>& paper_joints();

}  // namespace gaitcoach::robot
