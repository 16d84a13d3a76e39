#include "controller/cycle/sensor_channels.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

const std::array<std::string, kSensorChannelCount>& sensor_channel_names() {
  static const std::array<std::string, kSensorChannelCount> names{
      "acc_x_mps2",    "acc_y_mps2",    "acc_z_mps2",    "gyro_x_radps",
      "gyro_y_radps",  "gyro_z_radps",  "angle_x_rad",   "angle_y_rad",
      "fsr_LFsrFL_kg", "fsr_LFsrFR_kg", "fsr_LFsrRL_kg", "fsr_LFsrRR_kg",
      "fsr_RFsrFL_kg", "fsr_RFsrFR_kg", "fsr_RFsrRL_kg", "fsr_RFsrRR_kg"};
  return names;
}

SensorReading sensor_channels(const SensorFrame& f) {
  SensorReading v{};
  for (std::size_t k = 0; k < 3; ++k) {
    v[kAccX + k] = f.accelerometer_mps2[k];
    v[kGyroX + k] = f.gyroscope_radps[k];
  }
  v[kAngleX] = f.torso_angle_rad[0];
  v[kAngleY] = f.torso_angle_rad[1];
  for (std::size_t k = 0; k < kFsrCount; ++k) v[kFsrLFL + k] = f.fsr_kg[k];
  return v;
}

}  // namespace gaitcoach::controller
