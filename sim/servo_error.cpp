#include "sim/servo_error.hpp"
#include "sim/uses.hpp"

#include <algorithm>
#include <cmath>

namespace gaitcoach::sim {

ServoError draw_servo_error(const ServoErrorConfig& config, double factor, std::mt19937_64& rng) {
  ServoError e;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    const double z = std::clamp(gauss(rng), -3.0, 3.0);
    const double play = 0.5 + 0.5 * unit(rng);
    const double spread = 2.0 * unit(rng) - 1.0;
    e.encoder_offset_rad[j] = factor * config.offset_sigma_rad * z;
    e.backlash_rad[j] = factor * config.backlash_rad * play;
    e.kp_factor[j] = 1.0 + factor * config.kp_scatter * spread;
  }
  return e;
}

}  // namespace gaitcoach::sim
