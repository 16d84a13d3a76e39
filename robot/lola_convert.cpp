#include "robot/lola_convert.hpp"

namespace gaitcoach::robot {

JointArray<double> joints_from_lola(const LolaJointArray<float>& lola) {
  JointArray<double> out{};
  for (int k = 0; k < kLolaJointCount; ++k) {
    out[joint_from_lola(k)] = static_cast<double>(lola[static_cast<std::size_t>(k)]);
  }
  out[RHipYawPitch] = out[LHipYawPitch];
  return out;
}

LolaJointArray<float> lola_from_joints(const JointArray<double>& joints) {
  LolaJointArray<float> out{};
  for (int k = 0; k < kLolaJointCount; ++k) {
    out[static_cast<std::size_t>(k)] = static_cast<float>(joints[joint_from_lola(k)]);
  }
  return out;
}

SensorFrame sensor_frame_from_lola(const LolaSensorMessage& m, double time_s) {
  SensorFrame f;
  f.time_s = time_s;
  f.status = FrameStatus::kOk;
  f.joint_position_rad = joints_from_lola(m.position_rad);
  for (std::size_t i = 0; i < 3; ++i) {
    f.accelerometer_mps2[i] = -static_cast<double>(m.accelerometer_raw_mps2[i]);
    f.gyroscope_radps[i] = m.gyroscope_radps[i];
  }
  for (std::size_t i = 0; i < 2; ++i) f.torso_angle_rad[i] = m.angles_rad[i];
  for (std::size_t i = 0; i < f.fsr_kg.size(); ++i) f.fsr_kg[i] = m.fsr_kg[i];
  f.battery_charge = m.battery[0];
  return f;
}

LolaActuatorMessage lola_actuator_from_command(const JointCommand& command, const LolaLeds& leds) {
  LolaActuatorMessage m;
  m.position_rad = lola_from_joints(command.position_rad);
  m.stiffness = lola_from_joints(command.stiffness);
  m.leds = leds;
  m.sonar = std::array<bool, 2>{false, false};
  return m;
}

LolaSensorMessage lola_sensor_from_frame(const SensorFrame& frame,
                                         const JointArray<double>& stiffness,
                                         const LolaRobotConfig& config) {
  LolaSensorMessage m;
  m.stiffness = lola_from_joints(stiffness);
  m.position_rad = lola_from_joints(frame.joint_position_rad);
  m.battery = {static_cast<float>(frame.battery_charge), 0.0f, 0.0f, 0.0f};
  for (std::size_t i = 0; i < 3; ++i) {
    m.accelerometer_raw_mps2[i] = static_cast<float>(-frame.accelerometer_mps2[i]);
    m.gyroscope_radps[i] = static_cast<float>(frame.gyroscope_radps[i]);
  }
  for (std::size_t i = 0; i < 2; ++i)
    m.angles_rad[i] = static_cast<float>(frame.torso_angle_rad[i]);
  for (std::size_t i = 0; i < m.fsr_kg.size(); ++i)
    m.fsr_kg[i] = static_cast<float>(frame.fsr_kg[i]);
  m.robot_config = config;
  return m;
}

JointCommand command_from_lola(const LolaActuatorMessage& m) {
  JointCommand c;
  c.position_rad = joints_from_lola(m.position_rad);
  c.stiffness = joints_from_lola(m.stiffness);
  return c;
}

}  // namespace gaitcoach::robot
