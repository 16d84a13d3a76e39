#include "robot/joints.hpp"

#include <algorithm>
#include <stdexcept>

namespace gaitcoach::robot {
namespace {

constexpr std::array<JointInfo, kJointCount> kTable{{
    {"HeadYaw", HeadYaw, 0, -2.08567, 2.08567, 1.547, 8.26797},
    {"HeadPitch", HeadPitch, 1, -0.671952, 0.514872, 1.532, 7.19407},
    {"LShoulderPitch", LShoulderPitch, 2, -2.08567, 2.08567, 1.329, 8.26797},
    {"LShoulderRoll", LShoulderRoll, 3, -0.314159, 1.32645, 1.7835, 7.19407},
    {"LElbowYaw", LElbowYaw, 4, -2.08567, 2.08567, 1.547, 8.26797},
    {"LElbowRoll", LElbowRoll, 5, -1.54462, -0.0349066, 1.532, 7.19407},
    {"LWristYaw", LWristYaw, 6, -1.82387, 1.82387, 0.4075, 24.6229},
    {"LHand", LHand, 23, 0.0, 1.0, 0.292, 8.33},
    {"LHipYawPitch", LHipYawPitch, 7, -1.14529, 0.740718, 3.348, 4.16174},
    {"LHipRoll", LHipRoll, 8, -0.379435, 0.79046, 3.348, 4.16174},
    {"LHipPitch", LHipPitch, 9, -1.53589, 0.48398, 3.023, 6.40239},
    {"LKneePitch", LKneePitch, 10, -0.0923279, 2.11255, 3.023, 6.40239},
    {"LAnklePitch", LAnklePitch, 11, -1.18944, 0.922581, 3.023, 6.40239},
    {"LAnkleRoll", LAnkleRoll, 12, -0.397761, 0.768992, 3.348, 4.16174},
    {"RHipYawPitch", RHipYawPitch, -1, -1.14529, 0.740718, 3.348, 4.16174},
    {"RHipRoll", RHipRoll, 13, -0.79046, 0.379435, 3.348, 4.16174},
    {"RHipPitch", RHipPitch, 14, -1.53589, 0.48398, 3.0226, 6.40239},
    {"RKneePitch", RKneePitch, 15, -0.0923279, 2.11255, 3.0226, 6.40239},
    {"RAnklePitch", RAnklePitch, 16, -1.1863, 0.932006, 3.0226, 6.40239},
    {"RAnkleRoll", RAnkleRoll, 17, -0.768992, 0.397761, 3.348, 4.16174},
    {"RShoulderPitch", RShoulderPitch, 18, -2.08567, 2.08567, 1.329, 8.26797},
    {"RShoulderRoll", RShoulderRoll, 19, -1.32645, 0.314159, 1.783, 7.19407},
    {"RElbowYaw", RElbowYaw, 20, -2.08567, 2.08567, 1.547, 8.26797},
    {"RElbowRoll", RElbowRoll, 21, 0.0349066, 1.54462, 1.532, 7.19407},
    {"RWristYaw", RWristYaw, 22, -1.82387, 1.82387, 0.4075, 24.6229},
    {"RHand", RHand, 24, 0.0, 1.0, 0.292, 8.33},
}};

constexpr std::array<Joint, kLolaJointCount> lola_to_joint() {
  std::array<Joint, kLolaJointCount> out{};
  for (const auto& info : kTable) {
    if (info.lola_index >= 0) out[info.lola_index] = info.joint;
  }
  return out;
}
constexpr std::array<Joint, kLolaJointCount> kLolaToJoint = lola_to_joint();

constexpr std::array<Joint, 12> kPaperJoints{LShoulderRoll, RShoulderRoll, LHipRoll,   RHipRoll,
                                             LHipPitch,     RHipPitch,     LKneePitch, RKneePitch,
                                             LAnklePitch,   RAnklePitch,   LAnkleRoll, RAnkleRoll};

}  // namespace

const std::array<JointInfo, kJointCount>& joint_table() {
  return kTable;
}

const JointInfo& joint_info(Joint j) {
  return kTable.at(static_cast<std::size_t>(j));
}

double clamp_to_limits(Joint j, double position_rad) {
  const JointInfo& info = joint_info(j);
  return std::clamp(position_rad, info.lower_rad, info.upper_rad);
}

JointArray<double> clamp_to_limits(JointArray<double> q) {
  for (const JointInfo& info : kTable) {
    q[info.joint] = std::clamp(q[info.joint], info.lower_rad, info.upper_rad);
  }
  return q;
}

std::string_view joint_name(Joint j) {
  return joint_info(j).name;
}

std::optional<Joint> joint_by_name(std::string_view name) {
  for (const auto& info : kTable) {
    if (info.name == name) return info.joint;
  }
  return std::nullopt;
}

Joint joint_from_lola(int lola_index) {
  if (lola_index < 0 || lola_index >= kLolaJointCount) {
    throw std::out_of_range("LoLA joint index out of range");
  }
  return kLolaToJoint[static_cast<std::size_t>(lola_index)];
}

std::optional<int> lola_from_joint(Joint j) {
  const int k = joint_info(j).lola_index;
  if (k < 0) return std::nullopt;
  return k;
}

bool is_leg_joint(Joint j) {
  return j >= LHipYawPitch && j <= RAnkleRoll;
}

bool is_left(Joint j) {
  return joint_name(j).front() == 'L';
}

Joint mirror(Joint j) {
  const std::string_view name = joint_name(j);
  if (name.front() != 'L' && name.front() != 'R') return j;
  std::string other(name);
  other[0] = name.front() == 'L' ? 'R' : 'L';
  return *joint_by_name(other);
}

const std::array<Joint, 12>& paper_joints() {
  return kPaperJoints;
}

}  // namespace gaitcoach::robot
