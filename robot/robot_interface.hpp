#pragma once

#include <array>
#include <cstdint>

#include "robot/joints.hpp"

namespace gaitcoach::robot {

inline constexpr int kFsrCount = 8;
// FSR order, as LoLA sends them: left FL, FR, RL, RR, then right FL, FR, RL, RR.
enum Fsr : int { LFsrFL, LFsrFR, LFsrRL, LFsrRR, RFsrFL, RFsrFR, RFsrRL, RFsrRR };

// Why a sensor frame cannot be trusted. A controller that sees anything but kOk goes to its
// safe state.
enum class FrameStatus : std::uint8_t { kOk, kLost, kMalformed, kBatteryCritical };

// One control cycle's sensor readings, in gaitcoach's conventions: the accelerometer reads
// +9.81 m/s^2 on z when the torso is upright (the real LoLA stream has the opposite sign; its
// client converts), angles are the inertial unit's filtered torso roll (AngleX) and pitch
// (AngleY), FSRs are in kg.
struct SensorFrame {
  double time_s = 0.0;
  FrameStatus status = FrameStatus::kOk;
  JointArray<double> joint_position_rad{};
  std::array<double, 3> accelerometer_mps2{};
  std::array<double, 3> gyroscope_radps{};
  std::array<double, 2> torso_angle_rad{};  // AngleX (roll), AngleY (pitch)
  std::array<double, kFsrCount> fsr_kg{};
  double battery_charge = 1.0;  // 0..1
};

// One control cycle's command. RHipYawPitch is ignored: the robot drives it with
// LHipYawPitch's value, as the real Nao does.
struct JointCommand {
  JointArray<double> position_rad{};
  JointArray<double> stiffness{};  // 0..1 as on NAOqi and LoLA
};

// The hardware interface every controller talks to (ros2_control's read()/write()). One
// control cycle is read() then write(). The Bullet simulation and the real Nao's LoLA client
// both implement it; nothing that uses it knows which one it drives.
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Waits for and returns the next cycle's sensor frame.
  virtual SensorFrame read() = 0;
  // The command for the cycle whose frame was just read.
  virtual void write(const JointCommand& command) = 0;
  // The robot's control period: 20 ms in our simulation by default, 12 ms on LoLA.
  virtual double cycle_s() const = 0;
};

}  // namespace gaitcoach::robot
