#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "robot/model.hpp"
#include "sim/articulation.hpp"
#include "sim/sim_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// Where a foot's FSRs and sole are, and what its collision shapes are: the same for every
// physics engine.
struct FootGeometry {
  int body = -1;  // the articulation body carrying the ankle
  Eigen::Isometry3d ankle_in_body = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d sole_in_body = Eigen::Isometry3d::Identity();
  // The FSR rectangle in the ankle frame: x rear, x front, y right, y left.
  std::array<double, 4> fsr_rect{};
  // Each FSR's position in the ankle frame (on the sole plane): FL, FR, RL, RR.
  std::array<Eigen::Vector3d, 4> fsr_in_ankle{};
};

// Foot 0 is the left (l_ankle, l_sole), 1 the right. FSR positions come from the model's FSR
// frames where it has them, published defaults otherwise.
FootGeometry locate_foot(const Articulation& art, const RobotModel& model, int foot);

// A foot's collision shapes in its body frame. With pads, the model's shapes are raised by the
// edge clearance (a box keeps its top and loses that much height) and a grid of spheres over
// the FSR rectangle is added, their lowest points on the sole plane.
std::vector<CollisionShape> sole_shapes(const SoleConfig& sole, const FootGeometry& foot,
                                        const std::vector<CollisionShape>& shapes);

}  // namespace gaitcoach::sim
