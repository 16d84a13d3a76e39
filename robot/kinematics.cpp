#include "robot/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "robot/error.hpp"

namespace gaitcoach::robot {

namespace {

constexpr double kPi = std::numbers::pi;
// How far a model's leg may stray from the layout the analytic IK assumes (m, or unit axes).
constexpr double kLayoutTolerance = 1e-9;

int index(Side side) {
  return side == Side::kLeft ? 0 : 1;
}
const char* side_name(Side side) {
  return side == Side::kLeft ? "left" : "right";
}

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a;
}

// Distance from a to the interval [lo, hi]; 0 inside.
double outside_by(double a, double lo, double hi) {
  return a < lo ? lo - a : (a > hi ? a - hi : 0.0);
}

std::array<double, 6> to_array(const LegAngles& a) {
  return {a.hip_yaw_pitch, a.hip_roll, a.hip_pitch, a.knee_pitch, a.ankle_pitch, a.ankle_roll};
}
LegAngles to_leg_angles(const std::array<double, 6>& q) {
  return {q[0], q[1], q[2], q[3], q[4], q[5]};
}
std::array<double, 6> to_array(const ArmAngles& a) {
  return {a.shoulder_pitch, a.shoulder_roll, a.elbow_yaw, a.elbow_roll, a.wrist_yaw, a.hand};
}

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix();
}

double clamp_unit(double v) {
  return std::clamp(v, -1.0, 1.0);
}

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).cwiseAbs().maxCoeff() <= kLayoutTolerance;
}
bool has_no_rotation(const Eigen::Isometry3d& t) {
  return (t.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kLayoutTolerance;
}

struct FoldedJoint {
  const ModelJoint* joint;
  Eigen::Isometry3d origin;
};

// The moving joints from the torso down to end_link, with fixed joints folded into the next
// moving joint's origin (or into the tip).
std::vector<FoldedJoint> fold_chain(const RobotModel& model, const std::string& end_link,
                                    Eigen::Isometry3d& tip) {
  const auto torso = model.find_link("torso");
  if (!torso) throw InputError(model.source + ": the model has no link 'torso'");
  const auto end = model.find_link(end_link);
  if (!end) throw InputError(model.source + ": the model has no link '" + end_link + "'");
  std::vector<const ModelJoint*> path;
  int li = *end;
  while (li != *torso) {
    const int ji = model.links[static_cast<std::size_t>(li)].parent_joint;
    if (ji < 0) {
      throw InputError(model.source + ": link '" + end_link + "' does not hang from 'torso'");
    }
    const ModelJoint& j = model.joints[static_cast<std::size_t>(ji)];
    path.push_back(&j);
    li = j.parent_link;
  }
  std::reverse(path.begin(), path.end());
  std::vector<FoldedJoint> folded;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  for (const ModelJoint* j : path) {
    if (j->type == ModelJoint::Type::kFixed) {
      pending = pending * j->origin;
      continue;
    }
    if (j->type == ModelJoint::Type::kPrismatic) {
      throw InputError(model.source + ": joint '" + j->name +
                       "' is prismatic; a Nao limb has revolute joints only");
    }
    folded.push_back({j, pending * j->origin});
    pending = Eigen::Isometry3d::Identity();
  }
  tip = pending;
  return folded;
}

}  // namespace

const std::array<Joint, 6>& leg_joints(Side side) {
  static const std::array<Joint, 6> left = {LHipYawPitch, LHipRoll,    LHipPitch,
                                            LKneePitch,   LAnklePitch, LAnkleRoll};
  static const std::array<Joint, 6> right = {RHipYawPitch, RHipRoll,    RHipPitch,
                                             RKneePitch,   RAnklePitch, RAnkleRoll};
  return side == Side::kLeft ? left : right;
}

const std::array<Joint, 6>& arm_joints(Side side) {
  static const std::array<Joint, 6> left = {LShoulderPitch, LShoulderRoll, LElbowYaw,
                                            LElbowRoll,     LWristYaw,     LHand};
  static const std::array<Joint, 6> right = {RShoulderPitch, RShoulderRoll, RElbowYaw,
                                             RElbowRoll,     RWristYaw,     RHand};
  return side == Side::kLeft ? left : right;
}

LegAngles read_leg_angles(const JointArray<double>& joints_rad, Side side) {
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) q[i] = joints_rad[leg_joints(side)[i]];
  return to_leg_angles(q);
}

void write_leg_angles(const LegAngles& angles, Side side, JointArray<double>& joints_rad) {
  const auto q = to_array(angles);
  for (int i = 0; i < 6; ++i) joints_rad[leg_joints(side)[i]] = q[i];
}

ArmAngles read_arm_angles(const JointArray<double>& joints_rad, Side side) {
  const auto& j = arm_joints(side);
  return {joints_rad[j[0]], joints_rad[j[1]], joints_rad[j[2]],
          joints_rad[j[3]], joints_rad[j[4]], joints_rad[j[5]]};
}

void write_arm_angles(const ArmAngles& angles, Side side, JointArray<double>& joints_rad) {
  const auto q = to_array(angles);
  for (int i = 0; i < 6; ++i) joints_rad[arm_joints(side)[i]] = q[i];
}

void write_legs(const LegsIkResult& legs, JointArray<double>& joints_rad) {
  write_leg_angles(legs.left.angles, Side::kLeft, joints_rad);
  write_leg_angles(legs.right.angles, Side::kRight, joints_rad);
  joints_rad[LHipYawPitch] = legs.hip_yaw_pitch_rad;
  joints_rad[RHipYawPitch] = legs.hip_yaw_pitch_rad;
}

NaoKinematics::NaoKinematics(const RobotModel& model) {
  const auto build = [&](const std::string& end_link, const std::array<Joint, 6>& expected,
                         Chain<6>& chain) {
    const auto folded = fold_chain(model, end_link, chain.tip);
    std::string names;
    for (const auto& f : folded) names += (names.empty() ? "" : ", ") + f.joint->name;
    bool ok = folded.size() == expected.size();
    for (std::size_t i = 0; ok && i < expected.size(); ++i) {
      ok = folded[i].joint->name == joint_name(expected[i]);
    }
    if (!ok) {
      std::string want;
      for (Joint j : expected) want += (want.empty() ? "" : ", ") + std::string(joint_name(j));
      throw InputError(model.source + ": the chain from 'torso' to '" + end_link +
                       "' moves joints [" + names + "], expected [" + want + "]");
    }
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const ModelJoint& j = *folded[i].joint;
      ChainJoint& c = chain.joints[i];
      c.origin = folded[i].origin;
      c.origin_rotates = c.origin.linear() != Eigen::Matrix3d::Identity();
      c.axis = j.axis.normalized();
      if (j.mimic_of) {
        if (j.mimic_multiplier == 0.0) {
          throw InputError(model.source + ": joint '" + j.name + "' mimics with multiplier 0");
        }
        c.mimic_multiplier = j.mimic_multiplier;
        c.mimic_offset_rad = j.mimic_offset_rad;
      }
    }
  };

  for (Side side : {Side::kLeft, Side::kRight}) {
    const int s = index(side);
    const std::string prefix = side == Side::kLeft ? "l_" : "r_";
    build(prefix + "sole", leg_joints(side), legs_[s]);
    build(prefix + "gripper", arm_joints(side), arms_[s]);

    const auto& j = legs_[s].joints;
    const auto& names = leg_joints(side);
    const auto layout_error = [&](int i, const std::string& what) {
      return InputError(model.source + ": joint '" + std::string(joint_name(names[i])) + "' " +
                        what + ", which the analytic leg IK needs");
    };
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    if (std::abs(j[0].axis.x()) > kLayoutTolerance) {
      throw layout_error(0, "has an axis with an x component (it must lie in the y-z plane)");
    }
    for (int i : {1, 2, 5}) {
      if (!has_no_rotation(j[i].origin) ||
          !near(j[i].origin.translation(), Eigen::Vector3d::Zero())) {
        throw layout_error(i, "does not sit at its parent joint's origin");
      }
    }
    for (int i : {3, 4}) {
      const Eigen::Vector3d t = j[i].origin.translation();
      if (!has_no_rotation(j[i].origin) || std::abs(t.x()) > kLayoutTolerance ||
          std::abs(t.y()) > kLayoutTolerance || t.z() >= 0.0) {
        throw layout_error(i, "is not straight below its parent joint");
      }
    }
    for (int i : {1, 5}) {
      if (!near(j[i].axis, x)) throw layout_error(i, "does not turn about x");
    }
    for (int i : {2, 3, 4}) {
      if (!near(j[i].axis, y)) throw layout_error(i, "does not turn about y");
    }
    const double thigh = -j[3].origin.translation().z();
    const double tibia = -j[4].origin.translation().z();
    if (s == 0) {
      thigh_length_m_ = thigh;
      tibia_length_m_ = tibia;
    } else if (std::abs(thigh - thigh_length_m_) > kLayoutTolerance ||
               std::abs(tibia - tibia_length_m_) > kLayoutTolerance) {
      throw layout_error(3, "gives the right leg other segment lengths than the left");
    }

    LegGeometry& g = leg_geometry_[s];
    g.hip_in_torso = j[0].origin;
    g.sole_in_ankle = legs_[s].tip;
    Eigen::Vector3d a = j[0].axis;
    g.yaw_sign = a.z() < 0.0 ? -1.0 : 1.0;
    a *= g.yaw_sign;
    g.tilt_rad = std::atan2(-a.y(), a.z());
    for (int i = 0; i < 6; ++i) {
      // HipYawPitch is the motor's value for both legs: the left joint's limits.
      const Joint limit_joint = i == 0 ? LHipYawPitch : names[i];
      g.lower_rad[i] = joint_info(limit_joint).lower_rad;
      g.upper_rad[i] = joint_info(limit_joint).upper_rad;
    }
  }
}

Eigen::Isometry3d NaoKinematics::chain_pose(const ChainJoint* joints, const double* q, int n) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = joints[i];
    const double angle = j.mimic_multiplier * q[i] + j.mimic_offset_rad;
    p += r * j.origin.translation();
    if (j.origin_rotates) r = r * j.origin.linear();
    r = r * Eigen::AngleAxisd(angle, j.axis).toRotationMatrix();
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = p;
  return pose;
}

Eigen::Isometry3d NaoKinematics::ankle_fk(Side side, const LegAngles& angles) const {
  const auto q = to_array(angles);
  return chain_pose(legs_[index(side)].joints.data(), q.data(), 6);
}

Eigen::Isometry3d NaoKinematics::leg_fk(Side side, const LegAngles& angles) const {
  return ankle_fk(side, angles) * legs_[index(side)].tip;
}

Eigen::Isometry3d NaoKinematics::wrist_fk(Side side, const ArmAngles& angles) const {
  const auto q = to_array(angles);
  return chain_pose(arms_[index(side)].joints.data(), q.data(), 5);
}

Eigen::Isometry3d NaoKinematics::arm_fk(Side side, const ArmAngles& angles) const {
  const auto q = to_array(angles);
  const auto& chain = arms_[index(side)];
  return chain_pose(chain.joints.data(), q.data(), 6) * chain.tip;
}

IkResult NaoKinematics::leg_ik(Side side, const Eigen::Isometry3d& sole_in_torso, IkMode mode,
                               double hip_yaw_pitch_rad) const {
  const std::string what = std::string("leg IK: the ") + side_name(side) + " sole target";
  if (!sole_in_torso.matrix().allFinite()) throw InputError(what + " is not finite");
  const Eigen::Matrix3d r = sole_in_torso.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      r.determinant() < 0.0) {
    throw InputError(what + " has a rotation part that is not a rotation matrix");
  }
  if (mode == IkMode::kFull) return solve_full(side, sole_in_torso);
  if (!std::isfinite(hip_yaw_pitch_rad)) {
    throw InputError("leg IK: the fixed HipYawPitch for the " + std::string(side_name(side)) +
                     " leg is not finite");
  }
  return solve_fixed(side, sole_in_torso, hip_yaw_pitch_rad);
}

LegsIkResult NaoKinematics::legs_ik(const Eigen::Isometry3d& left_sole_in_torso,
                                    const Eigen::Isometry3d& right_sole_in_torso) const {
  LegsIkResult legs;
  legs.left = leg_ik(Side::kLeft, left_sole_in_torso, IkMode::kFull);
  legs.hip_yaw_pitch_rad = legs.left.angles.hip_yaw_pitch;
  legs.right =
      leg_ik(Side::kRight, right_sole_in_torso, IkMode::kFixedHipYawPitch, legs.hip_yaw_pitch_rad);
  return legs;
}

// In the hip frame turned by R_x(-tilt) the hip is yaw-roll-pitch. Working from the ankle
// back to the hip gives the knee from the hip-ankle distance, the ankle roll and pitch from
// the hip's direction seen from the ankle, and the three hip angles from what rotation is left.
IkResult NaoKinematics::solve_full(Side side, const Eigen::Isometry3d& sole_in_torso) const {
  const LegGeometry& g = leg_geometry_[index(side)];
  const ChainJoint& hyp = legs_[index(side)].joints[0];
  const double h = thigh_length_m_;
  const double t = tibia_length_m_;
  IkResult result;
  const Eigen::Isometry3d ankle_in_hip = Eigen::Isometry3d(rot_x(-g.tilt_rad)) *
                                         g.hip_in_torso.inverse() * sole_in_torso *
                                         g.sole_in_ankle.inverse();
  const Eigen::Matrix3d r = ankle_in_hip.linear();
  const Eigen::Vector3d d = -(r.transpose() * ankle_in_hip.translation());  // hip, ankle frame

  const double length = d.norm();
  const double length_clamped = std::clamp(length, std::abs(h - t), h + t);
  result.leg_length_clamped = length_clamped != length;
  std::array<double, 6> q{};
  q[3] = std::acos(clamp_unit((length_clamped * length_clamped - h * h - t * t) / (2.0 * h * t)));

  // Two ankle rolls see the hip straight above in the ankle's y-z plane; one lies in the limits.
  const double roll_a = std::atan2(d.y(), d.z());
  const double roll_b = wrap_angle(roll_a + kPi);
  q[5] = outside_by(roll_a, g.lower_rad[5], g.upper_rad[5]) <=
                 outside_by(roll_b, g.lower_rad[5], g.upper_rad[5])
             ? roll_a
             : roll_b;
  const double wx = d.x();
  const double wz = std::sin(q[5]) * d.y() + std::cos(q[5]) * d.z();
  const double vx = -h * std::sin(q[3]);
  const double vz = t + h * std::cos(q[3]);
  q[4] = wrap_angle(std::atan2(vx, vz) - std::atan2(wx, wz));

  const Eigen::Matrix3d m =
      r * rot_x(-q[5]) * Eigen::AngleAxisd(-(q[3] + q[4]), Eigen::Vector3d::UnitY()).matrix();
  const double yaw = std::atan2(-m(0, 1), m(1, 1));
  const double roll = std::asin(clamp_unit(m(2, 1)));
  q[2] = std::atan2(-m(2, 0), m(2, 2));
  q[1] = wrap_angle(roll + g.tilt_rad);
  const double joint_value = g.yaw_sign * yaw;
  q[0] = wrap_angle((joint_value - hyp.mimic_offset_rad) / hyp.mimic_multiplier);

  if (outside_by(q[0], g.lower_rad[0], g.upper_rad[0]) > kLimitSlack_rad) {
    // The best the leg can do with HipYawPitch on its limit.
    IkResult fixed =
        solve_fixed(side, sole_in_torso, std::clamp(q[0], g.lower_rad[0], g.upper_rad[0]));
    fixed.clamped = true;
    return fixed;
  }
  finish(side, sole_in_torso, q, result);
  return result;
}

// With HipYawPitch given the leg is roll-pitch-knee-pitch-roll: the hip roll sets the leg's
// plane through the ankle, the knee and hip pitch put the ankle there, and the ankle pitch and
// roll bring the sole normal to the target's (its heading is then what it is).
IkResult NaoKinematics::solve_fixed(Side side, const Eigen::Isometry3d& sole_in_torso,
                                    double hip_yaw_pitch_rad) const {
  const LegGeometry& g = leg_geometry_[index(side)];
  const ChainJoint& hyp = legs_[index(side)].joints[0];
  const double h = thigh_length_m_;
  const double t = tibia_length_m_;
  IkResult result;
  std::array<double, 6> q{};
  q[0] = hip_yaw_pitch_rad;
  const double joint_value = hyp.mimic_multiplier * hip_yaw_pitch_rad + hyp.mimic_offset_rad;
  const Eigen::Matrix3d unyaw =
      Eigen::AngleAxisd(-g.yaw_sign * joint_value, Eigen::Vector3d::UnitZ()).matrix() *
      rot_x(-g.tilt_rad);
  const Eigen::Isometry3d ankle = Eigen::Isometry3d(unyaw) * g.hip_in_torso.inverse() *
                                  sole_in_torso * g.sole_in_ankle.inverse();
  const Eigen::Vector3d p = ankle.translation();

  const double length = p.norm();
  const double length_clamped = std::clamp(length, std::abs(h - t), h + t);
  result.leg_length_clamped = length_clamped != length;
  q[3] = std::acos(clamp_unit((length_clamped * length_clamped - h * h - t * t) / (2.0 * h * t)));

  const double roll_a = std::atan2(p.y(), -p.z());
  const double roll_b = wrap_angle(roll_a + kPi);
  const double roll =
      outside_by(wrap_angle(roll_a + g.tilt_rad), g.lower_rad[1], g.upper_rad[1]) <=
              outside_by(wrap_angle(roll_b + g.tilt_rad), g.lower_rad[1], g.upper_rad[1])
          ? roll_a
          : roll_b;
  q[1] = wrap_angle(roll + g.tilt_rad);
  const double px = p.x();
  const double pz = -std::sin(roll) * p.y() + std::cos(roll) * p.z();
  const double ux = -t * std::sin(q[3]);
  const double uz = -h - t * std::cos(q[3]);
  q[2] = wrap_angle(std::atan2(px, pz) - std::atan2(ux, uz));

  // What the ankle must turn, decomposed pitch-roll-yaw; the yaw is the part the leg cannot do.
  const Eigen::Matrix3d n = rot_x(-roll) * ankle.linear();
  q[5] = std::asin(clamp_unit(-n(1, 2)));
  const double pitch = std::atan2(n(0, 2), n(2, 2));
  q[4] = wrap_angle(pitch - q[2] - q[3]);
  finish(side, sole_in_torso, q, result);
  return result;
}

void NaoKinematics::finish(Side side, const Eigen::Isometry3d& sole_in_torso,
                           std::array<double, 6>& q, IkResult& result) const {
  const LegGeometry& g = leg_geometry_[index(side)];
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(q[i])) q[i] = 0.0;  // unreachable by construction; never hand out NaN
    if (outside_by(q[i], g.lower_rad[i], g.upper_rad[i]) > kLimitSlack_rad) result.clamped = true;
    q[i] = std::clamp(q[i], g.lower_rad[i], g.upper_rad[i]);
  }
  if (result.leg_length_clamped) result.clamped = true;
  result.angles = to_leg_angles(q);
  const Eigen::Isometry3d reached = leg_fk(side, result.angles);
  result.position_error_m = (reached.translation() - sole_in_torso.translation()).norm();
  result.orientation_error_rad =
      Eigen::AngleAxisd(reached.linear().transpose() * sole_in_torso.linear()).angle();
  result.reachable = result.position_error_m <= kIkPositionTolerance_m &&
                     result.orientation_error_rad <= kIkOrientationTolerance_rad;
}

}  // namespace gaitcoach::robot
