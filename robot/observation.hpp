#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>

#include "robot/robot_interface.hpp"

namespace gaitcoach::robot {

// What a person watching the robot sees: the torso's pose and motion, the feet, whether it
// lies on the floor. In simulation it is ground truth; it stands for the eyes of the teacher and
// the tape measure of the evaluation, never for a controller's input.
struct Observation {
  double time_s = 0.0;
  Eigen::Vector3d torso_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond torso_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d torso_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d torso_angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d left_sole_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_sole_m = Eigen::Vector3d::Zero();
  bool left_contact = false;
  bool right_contact = false;
  double torso_roll_rad = 0.0;
  double torso_pitch_rad = 0.0;
  double torso_yaw_rad = 0.0;
  bool fallen = false;
  JointArray<double> joint_position_rad{};  // true positions, before any encoder
};

// A robot that can also be watched: the simulation, or a real robot with a motion-capture
// system. Trials of the evaluation harness and the teacher's demonstrations run on these.
class ObservedRobot : public RobotInterface {
 public:
  virtual Observation observe() const = 0;
};

// Makes the robot of one seeded trial.
using RobotFactory = std::function<std::unique_ptr<ObservedRobot>(std::uint64_t seed)>;

}  // namespace gaitcoach::robot
