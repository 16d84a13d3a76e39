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
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The simulation's ground truth: what a person watching the robot sees.
using GroundTruth = Observation;

// A pose of every simulated body, for rendering a trial.
struct BodyPose {
  std::string link;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// What the floor does to one foot over the last control cycle: ground truth, not a sensor.
struct FootContact {
  int points = 0;        // contact points pressing on the floor at the last physics step
  double force_n = 0.0;  // the floor's normal force, averaged over the cycle
  // The centre of pressure on the floor (world x, y), averaged over the cycle; NaN without
  // contact.
  Eigen::Vector2d cop_world_m = Eigen::Vector2d::Constant(std::nan(""));
};

// The Bullet Nao. Implements RobotInterface: read() advances the world by one control cycle
// (after the first call) and returns the sensor frame; write() queues the command.
class SimRobot : public ObservedRobot {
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
  Observation observe() const override { return ground_truth(); }
  std::vector<BodyPose> body_poses() const;
  double total_mass_kg() const;
  // Left and right foot.
  std::array<FootContact, 2> foot_contacts() const;
  // Each FSR's point on its sole in the world, in LoLA's order.
  std::array<Eigen::Vector3d, kFsrCount> fsr_world_m() const;
  // Left and right sole frames (on the sole plane under the ankle) in the world.
  std::array<Eigen::Isometry3d, 2> sole_poses_world() const;
  // The whole robot's centre of mass in the world.
  Eigen::Vector3d com_world_m() const;
  long physics_steps() const;
  // A hash of the full simulation state, for determinism checks.
  std::uint64_t state_hash() const;

  // The default standing posture: slightly bent knees, arms at the sides.
  static JointArray<double> standing_posture();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitcoach::sim
