#pragma once

#include "robot/joints.hpp"
#include "robot/lola_protocol.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::robot {

// Between LoLA's messages and gaitcoach's SensorFrame / JointCommand: LoLA joint order <-> the
// joint table (RHipYawPitch is LHipYawPitch's value, as the single motor drives both), and the
// accelerometer's sign (LoLA reads about -9.8 m/s^2 on z upright, gaitcoach +9.81; all three axes
// are negated, as SPL teams do). FSRs stay in kg, angles and the gyroscope pass through.

// LoLA slot k holds joint joint_from_lola(k); RHipYawPitch copies LHipYawPitch.
JointArray<double> joints_from_lola(const LolaJointArray<float>& lola);
// RHipYawPitch is dropped: LoLA does not carry it.
LolaJointArray<float> lola_from_joints(const JointArray<double>& joints);

// Status is left kOk: the caller decides what is lost, malformed or critical.
SensorFrame sensor_frame_from_lola(const LolaSensorMessage& message, double time_s);
LolaActuatorMessage lola_actuator_from_command(const JointCommand& command, const LolaLeds& leds);

// The server side, for a RobotInterface that is not a real Nao. SensorFrame does not carry
// stiffness, temperatures, currents, touch, sonar or status: stiffness is the caller's (the last
// commanded), the others are sent as 0. Battery is [charge, 0, 0, 0].
LolaSensorMessage lola_sensor_from_frame(const SensorFrame& frame,
                                         const JointArray<double>& stiffness,
                                         const LolaRobotConfig& config);
JointCommand command_from_lola(const LolaActuatorMessage& message);

}  // namespace gaitcoach::robot
