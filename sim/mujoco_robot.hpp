#pragma once

#include <memory>
#include <string>

#include "robot/model.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulated_robot.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The MuJoCo Nao: the same articulation as SimRobot's (sim/articulation.hpp: merged fixed
// joints, principal inertias with the armature in them), the same soles, servo law, sensors,
// noise and uncertainty draws, on MuJoCo 2.2's soft-constraint contacts. The model is written
// as MJCF from the articulation and compiled by MuJoCo's own loader; docs/simulation.md says
// where the engines cannot be the same.
class MujocoRobot : public SimulatedRobot {
 public:
  MujocoRobot(const RobotModel& model, const SimConfig& config);
  ~MujocoRobot() override;
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  SensorFrame read() override;
  void write(const JointCommand& command) override;
  double cycle_s() const override;

  void reset_posture(const JointArray<double>& posture_rad) override;
  GroundTruth ground_truth() const override;
  std::vector<BodyPose> body_poses() const override;
  double total_mass_kg() const override;
  std::array<FootContact, 2> foot_contacts() const override;
  std::array<Eigen::Vector3d, kFsrCount> fsr_world_m() const override;
  std::array<Eigen::Isometry3d, 2> sole_poses_world() const override;
  Eigen::Vector3d com_world_m() const override;
  long physics_steps() const override;
  double engine_step_seconds() const override;
  double servo_torque_nm(Joint joint) const override;
  std::uint64_t state_hash() const override;

  // The MJCF this robot was compiled from (for inspection and tests).
  const std::string& mjcf() const;
  // The floor's height under (x, y) as MuJoCo sees it (a ray cast down onto the floor geoms);
  // NaN off the floor.
  double floor_height_m(double x_m, double y_m) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitcoach::sim
