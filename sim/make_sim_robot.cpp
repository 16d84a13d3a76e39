#include "sim/mujoco_robot.hpp"
#include "sim/sim_robot.hpp"
#include "sim/simulated_robot.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

std::unique_ptr<SimulatedRobot> make_sim_robot(const RobotModel& model, const SimConfig& config) {
  if (config.physics == Physics::kMujoco) return std::make_unique<MujocoRobot>(model, config);
  return std::make_unique<SimRobot>(model, config);
}

}  // namespace gaitcoach::sim
