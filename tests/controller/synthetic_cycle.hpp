#pragma once

#include <cmath>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/walk/gait_common.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A walk-like cycle of T timesteps: the torso rolls from side to side over feet 100 mm apart,
// the feet move fore and aft and the right one lifts, the arms swing; the legs come from the
// Nao's own IK, so FK of every timestep is a real stance.
inline WalkCycle synthetic_walk_cycle(int T = 24, double timestep_s = 0.02) {
  WalkCycle cycle;
  cycle.timestep_s = timestep_s;
  for (int t = 0; t < T; ++t) {
    const double phase = 2 * M_PI * t / T;
    JointArray<double> q{};
    FeetTarget feet;
    feet.left_m = {0.012 * std::sin(phase), 0.050, -0.300};
    feet.right_m = {-0.012 * std::sin(phase), -0.050,
                    -0.300 + 0.012 * std::max(0.0, std::sin(phase))};
    legs_from_feet(nao_kinematics(), feet, 0.05, 0.06 * std::sin(phase), q);
    arms_posture(0.2 * std::sin(phase), q);
    q[LShoulderRoll] = 0.15 + 0.02 * std::cos(phase);
    q[RShoulderRoll] = -0.15 - 0.02 * std::cos(phase);
    cycle.commands.push_back(q);
  }
  return cycle;
}

// A sensor model with mu_s(t) = base_s + t * slope_s and a constant sigma for every channel.
inline SensorModel synthetic_sensor_model(int T, double sigma = 0.5) {
  SensorModel m;
  for (int t = 0; t < T; ++t) {
    std::array<double, kSensorChannelCount> mu{}, s{};
    for (int k = 0; k < kSensorChannelCount; ++k) {
      mu[static_cast<std::size_t>(k)] = 0.1 * k + 0.05 * t * (k % 3 == 0 ? 1 : -1);
      s[static_cast<std::size_t>(k)] = sigma;
    }
    mu[kAccZ] = 9.81;
    m.mean.push_back(mu);
    m.sigma.push_back(s);
  }
  return m;
}

}  // namespace gaitcoach::testing
