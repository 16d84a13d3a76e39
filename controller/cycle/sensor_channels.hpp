#pragma once

#include <array>
#include <string>

#include "controller/uses.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// The sensors the papers model, as named scalar channels: accelerometer (3), gyroscope (3),
// torso angles (2) and the eight FSRs. A SensorModel fits μ_s(t), σ_s(t) for each of these.
inline constexpr int kSensorChannelCount = 16;
enum SensorChannel : int {
  kAccX,
  kAccY,
  kAccZ,
  kGyroX,
  kGyroY,
  kGyroZ,
  kAngleX,
  kAngleY,
  kFsrLFL,
  kFsrLFR,
  kFsrLRL,
  kFsrLRR,
  kFsrRFL,
  kFsrRFR,
  kFsrRRL,
  kFsrRRR,
};

// One reading of every channel, in the order above.
using SensorReading = std::array<double, kSensorChannelCount>;

// Column names with units: "acc_x_mps2", "gyro_y_radps", "angle_x_rad", "fsr_LFsrFL_kg", ...
const std::array<std::string, kSensorChannelCount>& sensor_channel_names();
SensorReading sensor_channels(const SensorFrame& frame);

}  // namespace gaitcoach::controller
