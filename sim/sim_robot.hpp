#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "robot/model.hpp"
#include "robot/observation.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulated_robot.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The Bullet Nao. Implements RobotInterface: read() advances the world by one control cycle
// (after the first call) and returns the sensor frame; write() queues the command.
class SimRobot : public SimulatedRobot {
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
  void reset_posture(const JointArray<double>& posture_rad) override;

  GroundTruth ground_truth() const override;
  std::vector<BodyPose> body_poses() const override;
  double total_mass_kg() const override;
  // Left and right foot.
  std::array<FootContact, 2> foot_contacts() const override;
  // Each FSR's point on its sole in the world, in LoLA's order.
  std::array<Eigen::Vector3d, kFsrCount> fsr_world_m() const override;
  // Left and right sole frames (on the sole plane under the ankle) in the world.
  std::array<Eigen::Isometry3d, 2> sole_poses_world() const override;
  // The whole robot's centre of mass in the world.
  Eigen::Vector3d com_world_m() const override;
  long physics_steps() const override;
  double engine_step_seconds() const override;
  double servo_torque_nm(Joint joint) const override;
  // A hash of the full simulation state, for determinism checks.
  std::uint64_t state_hash() const override;

  // The default standing posture: slightly bent knees, arms at the sides.
  static JointArray<double> standing_posture();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitcoach::sim
