#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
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

// A simulated Nao, whatever physics engine moves it (SimConfig::physics). read() advances the
// world by one control cycle (after the first call) and returns the sensor frame; write()
// queues the command.
class SimulatedRobot : public ObservedRobot {
 public:
  // Puts the robot at rest in the given joint posture with both soles on the floor, torso
  // upright above the origin.
  virtual void reset_posture(const JointArray<double>& posture_rad) = 0;
  virtual GroundTruth ground_truth() const = 0;
  Observation observe() const override { return ground_truth(); }
  virtual std::vector<BodyPose> body_poses() const = 0;
  virtual double total_mass_kg() const = 0;
  // Left and right foot.
  virtual std::array<FootContact, 2> foot_contacts() const = 0;
  // Each FSR's point on its sole in the world, in LoLA's order.
  virtual std::array<Eigen::Vector3d, kFsrCount> fsr_world_m() const = 0;
  // Left and right sole frames (on the sole plane under the ankle) in the world.
  virtual std::array<Eigen::Isometry3d, 2> sole_poses_world() const = 0;
  // The whole robot's centre of mass in the world.
  virtual Eigen::Vector3d com_world_m() const = 0;
  virtual long physics_steps() const = 0;
  // Wall seconds spent inside the physics engine's own step (Bullet's stepSimulation, MuJoCo's
  // mj_step) since construction: the engine's share of a trial, which the benchmarks report.
  virtual double engine_step_seconds() const = 0;
  // The torque the servo law (sim/servo_law.hpp) gave `joint` at the last physics step.
  virtual double servo_torque_nm(Joint joint) const = 0;
  // A hash of the full simulation state, for determinism checks.
  virtual std::uint64_t state_hash() const = 0;
};

// The simulated robot of `config.physics`: a SimRobot (Bullet) or a MujocoRobot.
std::unique_ptr<SimulatedRobot> make_sim_robot(const RobotModel& model, const SimConfig& config);

}  // namespace gaitcoach::sim
