#include "controller/walk/gait_common.hpp"

#include <algorithm>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

const NaoKinematics& nao_kinematics() {
  static const NaoKinematics kinematics(builtin_nao_model());
  return kinematics;
}

void legs_from_feet(const NaoKinematics& kinematics, const FeetTarget& feet, double torso_pitch_rad,
                    double torso_roll_rad, JointArray<double>& joints) {
  // A level frame seen from a torso pitched by θ and rolled by φ: rotate by the inverse.
  const Eigen::Matrix3d level_to_torso =
      (Eigen::AngleAxisd(torso_roll_rad, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(torso_pitch_rad, Eigen::Vector3d::UnitY()))
          .toRotationMatrix()
          .transpose();
  for (Side side : {Side::kLeft, Side::kRight}) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = level_to_torso;
    target.translation() = level_to_torso * (side == Side::kLeft ? feet.left_m : feet.right_m);
    const IkResult ik = kinematics.leg_ik(side, target, IkMode::kFixedHipYawPitch, 0.0);
    write_leg_angles(ik.angles, side, joints);
  }
  joints[RHipYawPitch] = joints[LHipYawPitch] = 0.0;
}

void arms_posture(double swing_rad, JointArray<double>& joints) {
  joints[LShoulderPitch] = 1.45 - swing_rad;
  joints[RShoulderPitch] = 1.45 + swing_rad;
  joints[LShoulderRoll] = 0.15;
  joints[RShoulderRoll] = -0.15;
  joints[LElbowYaw] = -1.2;
  joints[RElbowYaw] = 1.2;
  joints[LElbowRoll] = -0.5;
  joints[RElbowRoll] = 0.5;
  joints[LWristYaw] = joints[RWristYaw] = 0.0;
  joints[LHand] = joints[RHand] = 0.0;
  joints[HeadYaw] = joints[HeadPitch] = 0.0;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

JointArray<double> StartBlend::apply(const SensorFrame& frame, const JointArray<double>& target,
                                     double t_s) {
  if (!captured_) {
    start_ = frame.joint_position_rad;
    captured_ = true;
  }
  const double w = smoothstep(t_s / duration_s_);
  JointArray<double> out{};
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = (1.0 - w) * start_[j] + w * target[j];
  return out;
}

double param(const nlohmann::json& overrides, const std::string& name, double value,
             std::vector<std::string>& known) {
  known.push_back(name);
  if (!overrides.contains(name)) return value;
  const auto& v = overrides.at(name);
  if (!v.is_number()) throw InputError("walk parameter '" + name + "' must be a number");
  return v.get<double>();
}

void refuse_unknown(const nlohmann::json& overrides, const std::vector<std::string>& known,
                    const std::string& engine) {
  for (const auto& [key, value] : overrides.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("the " + engine + " engine has no parameter '" + key + "' (it has " + list +
                       ")");
    }
  }
}

void KneeLead::apply(JointArray<double>& q, bool active) {
  const std::array<double, 2> planned{q[LKneePitch], q[RKneePitch]};
  if (has_last_ && active && lead_s_ > 0) {
    q[LKneePitch] += lead_s_ * (planned[0] - last_[0]) / cycle_s_;
    q[RKneePitch] += lead_s_ * (planned[1] - last_[1]) / cycle_s_;
  }
  last_ = planned;
  has_last_ = true;
}

}  // namespace gaitcoach::controller
