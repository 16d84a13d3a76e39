#pragma once

#include <cstdint>
#include <optional>

#include "controller/uses.hpp"
#include "robot/lola_protocol.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// A robot seen through LoLA's wire format without a socket: every frame and command is encoded
// and decoded exactly as LolaServer and LolaClient do it (float32 values, LoLA joint order,
// RHipYawPitch from LHipYawPitch, the accelerometer's sign, frame time = messages x cycle_s(),
// kBatteryCritical below the client's default threshold, kMalformed for an undecodable frame).
// A run in-process through it is therefore bit-identical to one over the socket against
// `gaitcoach sim-robot --lockstep` with the same robot.
class LolaWireRobot final : public RobotInterface {
 public:
  // `robot` is not owned and must outlive this.
  explicit LolaWireRobot(RobotInterface& robot, LolaRobotConfig config = {});

  SensorFrame read() override;
  void write(const JointCommand& command) override;
  double cycle_s() const override { return robot_.cycle_s(); }

 private:
  RobotInterface& robot_;
  LolaRobotConfig config_;
  // What LolaServer would write: the last good answer, or before one the first frame's
  // positions held at full stiffness. Its stiffness goes back in the sensor message.
  std::optional<JointCommand> last_;
  SensorFrame last_good_;
  std::uint64_t messages_ = 0;
};

}  // namespace gaitcoach::controller
