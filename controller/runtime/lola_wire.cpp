#include "controller/runtime/lola_wire.hpp"

#include <utility>

#include "controller/uses.hpp"
#include "robot/lola_client.hpp"
#include "robot/lola_convert.hpp"
#include "robot/lola_server.hpp"

namespace gaitcoach::controller {

LolaWireRobot::LolaWireRobot(RobotInterface& robot, LolaRobotConfig config)
    : robot_(robot), config_(std::move(config)) {
  // As LolaClient: no good frame yet means no known charge.
  last_good_.battery_charge = 0.0;
}

SensorFrame LolaWireRobot::read() {
  const SensorFrame raw = robot_.read();
  if (!last_) {
    JointCommand hold;
    hold.position_rad = raw.joint_position_rad;
    hold.stiffness.fill(LolaServerOptions{}.hold_stiffness);
    last_ = hold;
  }
  const auto bytes =
      encode_lola_sensor_message(lola_sensor_from_frame(raw, last_->stiffness, config_));
  const LolaDecoded<LolaSensorMessage> decoded = decode_lola_sensor_message(bytes);
  const double time_s = static_cast<double>(messages_++) * cycle_s();
  if (!decoded.ok()) {
    SensorFrame frame = last_good_;
    frame.time_s = time_s;
    frame.status = FrameStatus::kMalformed;
    return frame;
  }
  SensorFrame frame = sensor_frame_from_lola(*decoded.message, time_s);
  last_good_ = frame;
  if (frame.battery_charge < LolaClientOptions{}.battery_critical_charge) {
    frame.status = FrameStatus::kBatteryCritical;
  }
  return frame;
}

void LolaWireRobot::write(const JointCommand& command) {
  const auto bytes = encode_lola_actuator_message(lola_actuator_from_command(command, LolaLeds{}));
  const LolaDecoded<LolaActuatorMessage> decoded = decode_lola_actuator_message(bytes);
  // An undecodable answer (a NaN) repeats the last command, as LolaServer does.
  if (decoded.ok()) last_ = command_from_lola(*decoded.message);
  if (last_) robot_.write(*last_);
}

}  // namespace gaitcoach::controller
