#pragma once

#include <Eigen/Geometry>
#include <array>

#include "robot/joints.hpp"
#include "robot/model.hpp"

namespace gaitcoach::robot {

enum class Side { kLeft, kRight };

// One leg's six joint angles (rad). For the right leg hip_yaw_pitch is the value of the one
// shared HipYawPitch motor (RHipYawPitch mimics LHipYawPitch).
struct LegAngles {
  double hip_yaw_pitch = 0.0;
  double hip_roll = 0.0;
  double hip_pitch = 0.0;
  double knee_pitch = 0.0;
  double ankle_pitch = 0.0;
  double ankle_roll = 0.0;
};

// One arm's joint angles (rad; hand 0 closed .. 1 open, as the URDF's LHand/RHand joint).
struct ArmAngles {
  double shoulder_pitch = 0.0;
  double shoulder_roll = 0.0;
  double elbow_yaw = 0.0;
  double elbow_roll = 0.0;
  double wrist_yaw = 0.0;
  double hand = 0.0;
};

// The joints of one limb, in chain order from the torso outwards.
const std::array<Joint, 6>& leg_joints(Side side);
const std::array<Joint, 6>& arm_joints(Side side);

LegAngles read_leg_angles(const JointArray<double>& joints_rad, Side side);
// Writes the six joints of one leg. For the right leg this sets RHipYawPitch only: LHipYawPitch
// is the motor and belongs to the left leg (write a LegsIkResult to keep both in agreement).
void write_leg_angles(const LegAngles& angles, Side side, JointArray<double>& joints_rad);
ArmAngles read_arm_angles(const JointArray<double>& joints_rad, Side side);
void write_arm_angles(const ArmAngles& angles, Side side, JointArray<double>& joints_rad);

// Analytic leg IK is exact to rounding; a result within these of the target counts as reached.
inline constexpr double kIkPositionTolerance_m = 1e-6;
inline constexpr double kIkOrientationTolerance_rad = 1e-5;
// An angle this close outside a limit is rounding, not a clamp.
inline constexpr double kLimitSlack_rad = 1e-9;

enum class IkMode {
  // HipYawPitch held at the value given: the papers' walk. Five joints remain, so the sole's
  // position and sole plane are met exactly and its heading about the sole normal is what the
  // leg allows; a target with another heading is reported as not reachable.
  kFixedHipYawPitch,
  // HipYawPitch solved too (Graf et al. 2009): all six degrees of freedom of the sole.
  kFull,
};

struct IkResult {
  LegAngles angles;  // always finite and within the joint limits
  // FK(angles) meets the target within kIkPositionTolerance_m and kIkOrientationTolerance_rad.
  bool reachable = false;
  // Some angle was moved onto a joint limit, or the hip-ankle distance was cut to what the
  // thigh and tibia can span.
  bool clamped = false;
  bool leg_length_clamped = false;
  double position_error_m = 0.0;       // |p_fk - p_target| of the sole origin
  double orientation_error_rad = 0.0;  // angle of R_fk^T R_target
};

// Both legs with the one shared HipYawPitch.
struct LegsIkResult {
  IkResult left;
  IkResult right;  // solved with left.angles.hip_yaw_pitch fixed; its residual is reported
  double hip_yaw_pitch_rad = 0.0;
};

// Writes both legs, HipYawPitch (L and R) set to the shared value.
void write_legs(const LegsIkResult& legs, JointArray<double>& joints_rad);

// Forward and inverse kinematics of the Nao's legs and arms, in the torso frame. The chains are
// read once from a RobotModel into a few fixed transforms; the object is immutable afterwards,
// so one instance serves any number of threads.
class NaoKinematics {
 public:
  // Throws InputError naming the model and the joint when the model lacks a limb's joints, or
  // its legs do not have the layout the analytic IK needs (coincident hip and ankle axes, thigh
  // and tibia along -z, roll axes x and pitch axes y, a yaw-pitch axis in the y-z plane).
  explicit NaoKinematics(const RobotModel& model);

  // Pose of l_sole / r_sole in the torso frame.
  Eigen::Isometry3d leg_fk(Side side, const LegAngles& angles) const;
  // Pose of the ankle (the AnkleRoll joint's frame, l_ankle / r_ankle) in the torso frame.
  Eigen::Isometry3d ankle_fk(Side side, const LegAngles& angles) const;
  // Pose of l_gripper / r_gripper in the torso frame.
  Eigen::Isometry3d arm_fk(Side side, const ArmAngles& angles) const;
  // Pose of l_wrist / r_wrist (the frame after WristYaw) in the torso frame.
  Eigen::Isometry3d wrist_fk(Side side, const ArmAngles& angles) const;

  // Angles that put the sole at sole_in_torso. hip_yaw_pitch_rad is used by kFixedHipYawPitch
  // only. Throws InputError for a non-finite target or hip_yaw_pitch_rad, or a target whose
  // rotation is not a rotation.
  IkResult leg_ik(Side side, const Eigen::Isometry3d& sole_in_torso, IkMode mode,
                  double hip_yaw_pitch_rad = 0.0) const;
  // The left leg has priority (as on the robot): full IK for the left, then the right with
  // the left's HipYawPitch.
  LegsIkResult legs_ik(const Eigen::Isometry3d& left_sole_in_torso,
                       const Eigen::Isometry3d& right_sole_in_torso) const;

  double thigh_length_m() const { return thigh_length_m_; }
  double tibia_length_m() const { return tibia_length_m_; }

 private:
  struct ChainJoint {
    Eigen::Isometry3d origin;     // in the previous joint's frame, fixed joints folded in
    bool origin_rotates = false;  // most Nao joint origins do not; skip that product
    Eigen::Vector3d axis;
    double mimic_multiplier = 1.0;
    double mimic_offset_rad = 0.0;
  };
  template <int N>
  struct Chain {
    std::array<ChainJoint, N> joints;
    Eigen::Isometry3d tip;  // the end frame in the last joint's frame
  };
  // What the analytic IK of one leg needs, beyond its FK chain.
  struct LegGeometry {
    Eigen::Isometry3d hip_in_torso;  // the HipYawPitch joint frame at zero angle
    Eigen::Isometry3d sole_in_ankle;
    // The yaw-pitch axis is sign * R_x(tilt) * z; in the hip frame turned by R_x(-tilt) the
    // hip is an ordinary yaw(sign*q) - roll(q - tilt) - pitch joint.
    double tilt_rad = 0.0;
    double yaw_sign = 1.0;
    std::array<double, 6> lower_rad{};
    std::array<double, 6> upper_rad{};
  };

  static Eigen::Isometry3d chain_pose(const ChainJoint* joints, const double* q, int n);
  IkResult solve_full(Side side, const Eigen::Isometry3d& sole_in_torso) const;
  IkResult solve_fixed(Side side, const Eigen::Isometry3d& sole_in_torso,
                       double hip_yaw_pitch_rad) const;
  void finish(Side side, const Eigen::Isometry3d& sole_in_torso, std::array<double, 6>& q,
              IkResult& result) const;

  std::array<Chain<6>, 2> legs_;
  std::array<Chain<6>, 2> arms_;  // the last joint (hand) moves the gripper frame
  std::array<LegGeometry, 2> leg_geometry_;
  double thigh_length_m_ = 0.0;
  double tibia_length_m_ = 0.0;
};

}  // namespace gaitcoach::robot
