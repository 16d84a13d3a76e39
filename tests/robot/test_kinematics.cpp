#include "robot/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "robot/error.hpp"
#include "robot/model.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kTestPosition_m = 1e-4;  // 0.1 mm
constexpr double kTestOrientation_rad = 0.1 * kDeg;

const NaoKinematics& kin() {
  static const NaoKinematics k(builtin_nao_model());
  return k;
}

std::array<double, 6> as_array(const LegAngles& a) {
  return {a.hip_yaw_pitch, a.hip_roll, a.hip_pitch, a.knee_pitch, a.ankle_pitch, a.ankle_roll};
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// Uniform within each joint's limits shrunk by margin_rad; the knee at least min_knee_rad.
LegAngles random_leg(std::mt19937_64& rng, Side side, double margin_rad, double min_knee_rad) {
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) {
    const JointInfo& info = joint_info(i == 0 ? LHipYawPitch : leg_joints(side)[i]);
    double lo = info.lower_rad + margin_rad;
    const double hi = info.upper_rad - margin_rad;
    if (i == 3) lo = std::max(lo, min_knee_rad);
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return {q[0], q[1], q[2], q[3], q[4], q[5]};
}

ArmAngles random_arm(std::mt19937_64& rng, Side side) {
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) {
    const JointInfo& info = joint_info(arm_joints(side)[i]);
    q[i] = std::uniform_real_distribution<double>(info.lower_rad, info.upper_rad)(rng);
  }
  return {q[0], q[1], q[2], q[3], q[4], q[5]};
}

std::map<std::string, double> named(const LegAngles& a, Side side) {
  std::map<std::string, double> m;
  const auto q = as_array(a);
  for (int i = 0; i < 6; ++i) m[std::string(joint_name(leg_joints(side)[i]))] = q[i];
  // The model's RHipYawPitch mimics LHipYawPitch: the motor's value goes to the leader.
  m["LHipYawPitch"] = a.hip_yaw_pitch;
  return m;
}

std::map<std::string, double> named(const ArmAngles& a, Side side) {
  const std::array<double, 6> q = {a.shoulder_pitch, a.shoulder_roll, a.elbow_yaw,
                                   a.elbow_roll,     a.wrist_yaw,     a.hand};
  std::map<std::string, double> m;
  for (int i = 0; i < 6; ++i) m[std::string(joint_name(arm_joints(side)[i]))] = q[i];
  return m;
}

Eigen::Isometry3d model_pose(const std::string& link, const std::map<std::string, double>& q) {
  const RobotModel& model = builtin_nao_model();
  return model.link_pose("torso", q).inverse() * model.link_pose(link, q);
}

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double pos_m,
                      double rot_rad) {
  EXPECT_LE((a.translation() - b.translation()).norm(), pos_m);
  EXPECT_LE(rotation_angle(a.linear(), b.linear()), rot_rad);
}

void expect_finite_within_limits(const IkResult& r, Side side) {
  const auto q = as_array(r.angles);
  for (int i = 0; i < 6; ++i) {
    const JointInfo& info = joint_info(i == 0 ? LHipYawPitch : leg_joints(side)[i]);
    ASSERT_TRUE(std::isfinite(q[i])) << info.name;
    EXPECT_GE(q[i], info.lower_rad) << info.name;
    EXPECT_LE(q[i], info.upper_rad) << info.name;
  }
  EXPECT_TRUE(std::isfinite(r.position_error_m));
  EXPECT_TRUE(std::isfinite(r.orientation_error_rad));
}

const char* name(Side s) {
  return s == Side::kLeft ? "l_" : "r_";
}

TEST(LegFk, ZeroPosePutsTheSolesUnderTheHips) {
  // HipOffsetY 50, HipOffsetZ 85, ThighLength 100, TibiaLength 102.9, FootHeight 45.11 (V50).
  const double z_m = -(0.085 + 0.100 + 0.1029 + 0.04511);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const Eigen::Isometry3d sole = kin().leg_fk(side, {});
    const double y_m = side == Side::kLeft ? 0.05 : -0.05;
    EXPECT_NEAR(sole.translation().x(), 0.0, 1e-12);
    EXPECT_NEAR(sole.translation().y(), y_m, 1e-12);
    EXPECT_NEAR(sole.translation().z(), z_m, 1e-12);
    EXPECT_LE(rotation_angle(sole.linear(), Eigen::Matrix3d::Identity()), 1e-12);
    expect_same_pose(sole, model_pose(std::string(name(side)) + "sole", {}), 1e-12, 1e-12);
  }
}

TEST(LegFk, MatchesTheModelsLinkPoseForRandomAngles) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 300; ++n) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegAngles q = random_leg(rng, side, 0.0, -1.0);
      const auto m = named(q, side);
      expect_same_pose(kin().leg_fk(side, q), model_pose(std::string(name(side)) + "sole", m),
                       1e-12, 1e-12);
      expect_same_pose(kin().ankle_fk(side, q), model_pose(std::string(name(side)) + "ankle", m),
                       1e-12, 1e-12);
    }
  }
}

TEST(ArmFk, MatchesTheModelsLinkPoseForRandomAngles) {
  std::mt19937_64 rng(12);
  for (int n = 0; n < 300; ++n) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const ArmAngles q = random_arm(rng, side);
      const auto m = named(q, side);
      expect_same_pose(kin().arm_fk(side, q), model_pose(std::string(name(side)) + "gripper", m),
                       1e-12, 1e-12);
      expect_same_pose(kin().wrist_fk(side, q), model_pose(std::string(name(side)) + "wrist", m),
                       1e-12, 1e-12);
    }
  }
}

TEST(ArmFk, ZeroPoseHandIsStraightAhead) {
  // Shoulder (0, 98, 100), upper arm 105 + elbow offset 15, lower arm 55.95, hand 57.75 / -12.31.
  const Eigen::Vector3d p = kin().arm_fk(Side::kLeft, {}).translation();
  EXPECT_NEAR(p.x(), 0.105 + 0.05595 + 0.05775, 1e-12);
  EXPECT_NEAR(p.y(), 0.098 + 0.015, 1e-12);
  EXPECT_NEAR(p.z(), 0.100 - 0.01231, 1e-12);
}

TEST(LegIk, FullIkReachesEveryPoseTheLegCanTake) {
  std::mt19937_64 rng(21);
  double worst_pos_m = 0.0;
  double worst_rot_rad = 0.0;
  for (int n = 0; n < 3000; ++n) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const Eigen::Isometry3d target = kin().leg_fk(side, random_leg(rng, side, 0.0, 0.05));
      const IkResult r = kin().leg_ik(side, target, IkMode::kFull);
      ASSERT_TRUE(r.reachable) << "sample " << n << " pos " << r.position_error_m << " rot "
                               << r.orientation_error_rad;
      ASSERT_FALSE(r.clamped) << "sample " << n;
      const Eigen::Isometry3d reached = kin().leg_fk(side, r.angles);
      worst_pos_m = std::max(worst_pos_m, (reached.translation() - target.translation()).norm());
      worst_rot_rad = std::max(worst_rot_rad, rotation_angle(reached.linear(), target.linear()));
      EXPECT_NEAR(r.position_error_m, (reached.translation() - target.translation()).norm(), 1e-12);
    }
  }
  EXPECT_LE(worst_pos_m, kTestPosition_m);
  EXPECT_LE(worst_rot_rad, kTestOrientation_rad);
}

TEST(LegIk, FullIkGivesBackTheAnglesWhereTheSolutionIsUnique) {
  std::mt19937_64 rng(22);
  const RobotModel& model = builtin_nao_model();
  int checked = 0;
  for (int n = 0; n < 3000; ++n) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegAngles q = random_leg(rng, side, 0.05, 0.1);
      // Away from the ankle-roll singularity too (the hip on the ankle's roll axis).
      const std::string hyp = side == Side::kLeft ? "LHipYawPitch" : "RHipYawPitch";
      const Eigen::Vector3d hip_in_ankle =
          kin().ankle_fk(side, q).inverse() * model.joint(hyp).origin.translation();
      if (std::hypot(hip_in_ankle.y(), hip_in_ankle.z()) < 0.03) continue;
      const IkResult r = kin().leg_ik(side, kin().leg_fk(side, q), IkMode::kFull);
      const auto want = as_array(q);
      const auto got = as_array(r.angles);
      for (int i = 0; i < 6; ++i) ASSERT_NEAR(got[i], want[i], 1e-7) << "sample " << n << " j" << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST(LegIk, FixedHipYawPitchReachesWhatTheFiveOtherJointsCan) {
  std::mt19937_64 rng(23);
  for (double hyp_rad : {0.0, -0.4, 0.3}) {
    for (int n = 0; n < 1000; ++n) {
      for (Side side : {Side::kLeft, Side::kRight}) {
        LegAngles q = random_leg(rng, side, 0.0, 0.05);
        q.hip_yaw_pitch = hyp_rad;
        const IkResult r =
            kin().leg_ik(side, kin().leg_fk(side, q), IkMode::kFixedHipYawPitch, hyp_rad);
        ASSERT_TRUE(r.reachable) << "hyp " << hyp_rad << " sample " << n;
        ASSERT_FALSE(r.clamped);
        EXPECT_EQ(r.angles.hip_yaw_pitch, hyp_rad);
        EXPECT_LE(r.position_error_m, kTestPosition_m);
        EXPECT_LE(r.orientation_error_rad, kTestOrientation_rad);
      }
    }
  }
}

TEST(LegIk, FixedHipYawPitchKeepsPositionAndSolePlaneOfATurnedTarget) {
  std::mt19937_64 rng(24);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    LegAngles q = random_leg(rng, Side::kLeft, 0.1, 0.3);
    q.hip_yaw_pitch = 0.0;
    Eigen::Isometry3d target = kin().leg_fk(Side::kLeft, q);
    target.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));  // about the sole normal
    const IkResult r = kin().leg_ik(Side::kLeft, target, IkMode::kFixedHipYawPitch, 0.0);
    expect_finite_within_limits(r, Side::kLeft);
    if (r.clamped) continue;
    EXPECT_FALSE(r.reachable);
    EXPECT_LE(r.position_error_m, 1e-9);
    EXPECT_GT(r.orientation_error_rad, 0.1);
    const Eigen::Isometry3d reached = kin().leg_fk(Side::kLeft, r.angles);
    EXPECT_LE((reached.linear().col(2) - target.linear().col(2)).norm(), 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 400);
}

TEST(LegIk, TurnedSoleIsReachedByTheFullIk) {
  // Standing with the left foot turned out 20 degrees needs HipYawPitch.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 0.01, 0.06, -0.30;
  target.rotate(Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitZ()));
  const IkResult r = kin().leg_ik(Side::kLeft, target, IkMode::kFull);
  EXPECT_TRUE(r.reachable);
  EXPECT_FALSE(r.clamped);
  EXPECT_LT(r.angles.hip_yaw_pitch, -0.1);
  expect_same_pose(kin().leg_fk(Side::kLeft, r.angles), target, kTestPosition_m,
                   kTestOrientation_rad);
}

TEST(LegIk, FarTargetIsReportedUnreachableWithFiniteAngles) {
  for (Side side : {Side::kLeft, Side::kRight}) {
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(1.0, 0.0, -0.3), Eigen::Vector3d(0.0, 0.0, -1.0),
          Eigen::Vector3d(0.0, 0.05, -0.085), Eigen::Vector3d(0.0, 0.0, 1.0)}) {
      for (IkMode mode : {IkMode::kFull, IkMode::kFixedHipYawPitch}) {
        Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
        target.translation() = p;
        const IkResult r = kin().leg_ik(side, target, mode);
        EXPECT_FALSE(r.reachable) << p.transpose();
        EXPECT_TRUE(r.clamped) << p.transpose();
        EXPECT_GT(r.position_error_m, 0.001);
        expect_finite_within_limits(r, side);
      }
    }
  }
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 1.0, 0.05, -0.3;
  EXPECT_TRUE(kin().leg_ik(Side::kLeft, far, IkMode::kFull).leg_length_clamped);
}

TEST(LegIk, TargetBeyondAJointLimitIsClampedNotSilently) {
  // The left sole far under the right hip needs more inward hip roll than the joint allows.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 0.0, -0.08, -0.28;
  for (IkMode mode : {IkMode::kFull, IkMode::kFixedHipYawPitch}) {
    const IkResult r = kin().leg_ik(Side::kLeft, target, mode);
    EXPECT_TRUE(r.clamped);
    EXPECT_FALSE(r.leg_length_clamped);
    EXPECT_FALSE(r.reachable);
    expect_finite_within_limits(r, Side::kLeft);
    EXPECT_NEAR(r.position_error_m,
                (kin().leg_fk(Side::kLeft, r.angles).translation() - target.translation()).norm(),
                1e-12);
  }
}

TEST(LegIk, BadTargetsAreInputErrors) {
  Eigen::Isometry3d nan_target = Eigen::Isometry3d::Identity();
  nan_target.translation() << std::nan(""), 0.05, -0.3;
  EXPECT_THROW(kin().leg_ik(Side::kLeft, nan_target, IkMode::kFull), InputError);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 1) = 0.5;
  EXPECT_THROW(kin().leg_ik(Side::kRight, sheared, IkMode::kFull), InputError);
  EXPECT_THROW(
      kin().leg_ik(Side::kLeft, Eigen::Isometry3d::Identity(), IkMode::kFixedHipYawPitch, INFINITY),
      InputError);
}

TEST(LegsIk, RightLegSharesTheLeftsHipYawPitch) {
  std::mt19937_64 rng(31);
  for (int n = 0; n < 1000; ++n) {
    const LegAngles ql = random_leg(rng, Side::kLeft, 0.0, 0.05);
    LegAngles qr = random_leg(rng, Side::kRight, 0.0, 0.05);
    qr.hip_yaw_pitch = ql.hip_yaw_pitch;
    const LegsIkResult r =
        kin().legs_ik(kin().leg_fk(Side::kLeft, ql), kin().leg_fk(Side::kRight, qr));
    ASSERT_TRUE(r.left.reachable);
    ASSERT_TRUE(r.right.reachable) << "sample " << n;
    EXPECT_EQ(r.left.angles.hip_yaw_pitch, r.hip_yaw_pitch_rad);
    EXPECT_EQ(r.right.angles.hip_yaw_pitch, r.hip_yaw_pitch_rad);
  }
}

TEST(LegsIk, ConflictingHipYawPitchFavoursTheLeftAndReportsTheRightsResidual) {
  std::mt19937_64 rng(32);
  int conflicts = 0;
  for (int n = 0; n < 300; ++n) {
    LegAngles ql = random_leg(rng, Side::kLeft, 0.1, 0.3);
    LegAngles qr = random_leg(rng, Side::kRight, 0.1, 0.3);
    ql.hip_yaw_pitch = -0.1;
    qr.hip_yaw_pitch = -0.5;
    const Eigen::Isometry3d right_target = kin().leg_fk(Side::kRight, qr);
    const LegsIkResult r = kin().legs_ik(kin().leg_fk(Side::kLeft, ql), right_target);
    EXPECT_TRUE(r.left.reachable);
    EXPECT_NEAR(r.hip_yaw_pitch_rad, -0.1, 1e-9);
    EXPECT_FALSE(r.right.reachable);
    const Eigen::Isometry3d reached = kin().leg_fk(Side::kRight, r.right.angles);
    EXPECT_NEAR(r.right.orientation_error_rad,
                rotation_angle(reached.linear(), right_target.linear()), 1e-9);
    EXPECT_GT(r.right.orientation_error_rad + r.right.position_error_m, 1e-3);
    ++conflicts;
  }
  EXPECT_EQ(conflicts, 300);
}

TEST(LegsIk, WriteLegsCommandsOneHipYawPitch) {
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity();
  left.translation() << 0.02, 0.05, -0.30;
  left.rotate(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d right = Eigen::Isometry3d::Identity();
  right.translation() << -0.02, -0.05, -0.30;
  const LegsIkResult r = kin().legs_ik(left, right);
  JointArray<double> joints{};
  write_legs(r, joints);
  EXPECT_EQ(joints[LHipYawPitch], joints[RHipYawPitch]);
  EXPECT_EQ(joints[LHipYawPitch], r.hip_yaw_pitch_rad);
  EXPECT_EQ(joints[RKneePitch], r.right.angles.knee_pitch);
}

TEST(JointArrayHelpers, LegAndArmAnglesRoundTrip) {
  JointArray<double> joints{};
  for (int i = 0; i < kJointCount; ++i) joints[i] = 0.01 * (i + 1);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const LegAngles leg = read_leg_angles(joints, side);
    EXPECT_EQ(leg.knee_pitch, joints[side == Side::kLeft ? LKneePitch : RKneePitch]);
    EXPECT_EQ(leg.hip_yaw_pitch, joints[side == Side::kLeft ? LHipYawPitch : RHipYawPitch]);
    const ArmAngles arm = read_arm_angles(joints, side);
    EXPECT_EQ(arm.elbow_roll, joints[side == Side::kLeft ? LElbowRoll : RElbowRoll]);
    JointArray<double> copy{};
    write_leg_angles(leg, side, copy);
    write_arm_angles(arm, side, copy);
    for (Joint j : leg_joints(side)) EXPECT_EQ(copy[j], joints[j]);
    for (Joint j : arm_joints(side)) EXPECT_EQ(copy[j], joints[j]);
  }
}

TEST(NaoKinematics, OneInstanceServesManyThreads) {
  std::mt19937_64 rng(41);
  std::vector<LegAngles> qs;
  for (int n = 0; n < 2000; ++n) qs.push_back(random_leg(rng, Side::kLeft, 0.0, 0.05));
  const auto solve_all = [&](std::vector<LegAngles>& out) {
    for (const LegAngles& q : qs) {
      out.push_back(kin().leg_ik(Side::kLeft, kin().leg_fk(Side::kLeft, q), IkMode::kFull).angles);
    }
  };
  std::vector<LegAngles> serial, a, b;
  solve_all(serial);
  std::thread ta([&] { solve_all(a); });
  std::thread tb([&] { solve_all(b); });
  ta.join();
  tb.join();
  for (std::size_t i = 0; i < qs.size(); ++i) {
    EXPECT_EQ(as_array(a[i]), as_array(serial[i]));
    EXPECT_EQ(as_array(b[i]), as_array(serial[i]));
  }
}

TEST(NaoKinematics, ModelWithAnotherLegLayoutIsAnInputError) {
  RobotModel bent = builtin_nao_model();
  bent.joints[static_cast<std::size_t>(*bent.find_joint("LKneePitch"))].origin.translation().x() =
      0.01;
  EXPECT_THROW(NaoKinematics{bent}, InputError);
  RobotModel missing = builtin_nao_model();
  missing.joints[static_cast<std::size_t>(*missing.find_joint("RAnkleRoll"))].type =
      ModelJoint::Type::kFixed;
  try {
    NaoKinematics k(missing);
    FAIL() << "a leg without RAnkleRoll was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r_sole"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gaitcoach
