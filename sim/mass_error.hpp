#pragma once

#include <random>

#include "robot/model.hpp"
#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// Source 5 of the uncertainty model: the model with every link's mass (and inertia with it)
// and centre of mass a little off, as a real robot differs from its URDF. Draws four numbers
// per link in model order, massless links included, so that a link's draw depends only on its
// place in the model. factor 0 returns the model unchanged.
RobotModel perturb_masses(const RobotModel& model, const MassErrorConfig& config, double factor,
                          std::mt19937_64& rng);

}  // namespace gaitcoach::sim
