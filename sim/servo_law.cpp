#include "sim/servo_law.hpp"

#include <algorithm>
#include <cmath>
#include "sim/uses.hpp"

namespace gaitcoach::sim {

bool is_roll_group(Joint j) {
  return j == LHipYawPitch || j == RHipYawPitch || j == LHipRoll || j == RHipRoll ||
         j == LAnkleRoll || j == RAnkleRoll;
}

JointArray<double> servo_armature(const ServoConfig& sc) {
  JointArray<double> armature{};
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    if (is_leg_joint(j)) {
      armature[j] = is_roll_group(j) ? sc.leg_armature_kgm2_roll : sc.leg_armature_kgm2_pitch;
    } else {
      armature[j] = sc.arm_armature_kgm2;
    }
  }
  return armature;
}

ServoParams servo_params(Joint j, const ServoConfig& sc, double inertia, double link_inertia,
                         double kp_factor, double armature_kgm2) {
  const JointInfo& info = joint_table()[static_cast<std::size_t>(j)];
  ServoParams p;
  if (is_leg_joint(j)) {
    p.kp = sc.leg_kp_nm_per_rad;
    // NAO6 datasheet: 65 mN·m stall through 201.3 (roll group) or 130.85 (pitch group).
    p.stall_torque_nm = sc.torque_scale * (is_roll_group(j) ? 13.1 : 8.5);
    p.no_load_speed_radps = is_roll_group(j) ? 4.53 : 6.96;
  } else {
    p.kp = (j == HeadYaw || j == HeadPitch) ? sc.head_kp_nm_per_rad : sc.arm_kp_nm_per_rad;
    p.stall_torque_nm = info.urdf_effort_nm;
    p.no_load_speed_radps = info.urdf_velocity_radps;
  }
  p.kp *= kp_factor;
  p.motor_inertia_kgm2 = std::max(armature_kgm2, 1e-5);
  p.kd = 2.0 * sc.damping_ratio * std::sqrt(p.kp * inertia);
  p.friction_nm_per_radps = 0.01;
  if (sc.damping == ServoDamping::kImplicit) p.damping_inertia_kgm2 = link_inertia;
  return p;
}

double servo_torque(const ServoParams& p, double target_rad, double stiffness_in, double q,
                    double qd, double encoder_offset_rad, double b, DriveState& d, double dt,
                    bool driven) {
  double tau = -p.friction_nm_per_radps * qd;
  if (!driven) return tau;
  // The Nao's magnetic encoders sit on the joint's axis, so the servo closes its loop on the
  // joint itself (offset by the calibration error), on the far side of the gear play.
  const double measured = q + encoder_offset_rad;
  const double stiffness = std::clamp(stiffness_in, 0.0, 1.0);
  // Backward Euler on the joint's own link: the damping at the speed the link would end the
  // step with under the damping alone.
  const double kd =
      p.damping_inertia_kgm2 > 0 ? p.kd / (1.0 + dt * p.kd / p.damping_inertia_kgm2) : p.kd;
  const double pd = p.kp * (target_rad - measured) - kd * qd;
  // The motor's torque-speed line: less torque the faster it already turns that way.
  const double speed = b > 0 && d.side == 0 ? d.motor_radps : qd;
  double cap = stiffness * p.stall_torque_nm;
  if (pd * speed > 0) cap *= std::max(0.0, 1.0 - std::abs(speed) / p.no_load_speed_radps);
  const double motor_nm = std::clamp(pd, -cap, cap);
  if (b <= 0) {
    tau += motor_nm;
  } else if (d.side != 0 && motor_nm * d.side >= 0) {
    // Pressing on a face of the gap: the gear train is one body with the joint.
    tau += motor_nm;
    d.motor_rad = q + d.side * b;
    d.motor_radps = qd;
  } else {
    // Pulling away from the face, or crossing: the rotor turns on its own until it meets a
    // face, and the joint feels only the gear train's friction meanwhile.
    d.side = 0;
    d.motor_radps += motor_nm / p.motor_inertia_kgm2 * dt;
    d.motor_rad += d.motor_radps * dt;
    const double gap = d.motor_rad - q;
    if (gap >= b || gap <= -b) {
      d.side = gap > 0 ? 1 : -1;
      d.motor_rad = q + d.side * b;
      d.motor_radps = qd;
    }
  }
  return tau;
}

}  // namespace gaitcoach::sim
