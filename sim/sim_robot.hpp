#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "robot/model.hpp"
#include "robot/robot_interface.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach {

// The simulation's ground truth: what a person watching the robot sees. Only the evaluation
// harness and the synthetic teacher's eyes use it; a controller never does.
struct GroundTruth {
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
  bool fallen = false;
  JointArray<double> joint_position_rad{};  // true positions, before the encoder
};

// A pose of every simulated body, for rendering a trial.
struct BodyPose {
  std::string link;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// The Bullet Nao. Implements RobotInterface: read() advances the world by one control cycle
// (after the first call) and returns the sensor frame; write() queues the command.
class SimRobot : public RobotInterface {
 public:
  SimRobot(const RobotModel& model, const SimConfig& config);
  ~SimRobot() override;
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  SensorFrame read() override;
  void write(const JointCommand& command) override;
  double cycle_s() const override;

  // Puts the robot at rest in the given joint posture with both soles on the floor, torso
  // upright above the origin. Called by the constructor with the default standing posture.
  void reset_posture(const JointArray<double>& posture_rad);

  GroundTruth ground_truth() const;
  std::vector<BodyPose> body_poses() const;
  double total_mass_kg() const;
  long physics_steps() const;
  // A hash of the full simulation state, for determinism checks.
  std::uint64_t state_hash() const;

  // The default standing posture: slightly bent knees, arms at the sides.
  static JointArray<double> standing_posture();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitcoach
