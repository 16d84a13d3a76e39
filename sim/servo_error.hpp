#pragma once

#include <random>

#include "robot/joints.hpp"
#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// One trial's servo imperfections (source 1 of the uncertainty model), per joint.
struct ServoError {
  JointArray<double> encoder_offset_rad{};  // the encoder reads the joint this much high
  JointArray<double> backlash_rad{};        // half-width of the gear play
  JointArray<double> kp_factor{};           // multiplies the nominal position gain
};

// Draws every joint's values in joint-table order (the same number of draws whatever the
// magnitudes), scaled by `factor` (UncertaintyConfig::factor). factor 0 gives a perfect servo.
ServoError draw_servo_error(const ServoErrorConfig& config, double factor, std::mt19937_64& rng);

}  // namespace gaitcoach::sim
