#include "sim/mass_error.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

RobotModel perturb_masses(const RobotModel& model, const MassErrorConfig& config, double factor,
                          std::mt19937_64& rng) {
  RobotModel out = model;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (Link& link : out.links) {
    const double mass_factor = 1.0 + factor * config.mass_fraction * unit(rng);
    Eigen::Vector3d com_offset_m;
    for (int k = 0; k < 3; ++k) com_offset_m[k] = factor * config.com_offset_m * unit(rng);
    if (link.mass_kg <= 0) continue;  // a bare frame stays one: no mass to move
    link.mass_kg *= mass_factor;
    link.inertia_kgm2 *= mass_factor;
    link.com_m += com_offset_m;
  }
  return out;
}

}  // namespace gaitcoach::sim
