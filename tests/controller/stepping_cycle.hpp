#pragma once

#include <algorithm>
#include <cmath>

#include "controller/cycle/walk_cycle.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A gentle stepping-in-place cycle around the simulation's standing posture: the hips sway from
// side to side, each leg bends in turn (hip, knee and ankle pitch together, so the sole stays
// level), the arms swing against the legs. Written in joint space, without a walk engine, for
// tests and benchmarks that need a moving cycle in a second rather than a captured one.
inline WalkCycle stepping_cycle(int T = 50, double timestep_s = 0.02, double lift_rad = 0.08) {
  WalkCycle cycle;
  cycle.timestep_s = timestep_s;
  const JointArray<double> stand = SimRobot::standing_posture();
  for (int t = 0; t < T; ++t) {
    const double phase = 2 * M_PI * t / T;
    JointArray<double> q = stand;
    const double sway_rad = 0.04 * std::sin(phase);
    q[LHipRoll] = q[RHipRoll] = sway_rad;
    q[LAnkleRoll] = q[RAnkleRoll] = -sway_rad;
    // Both hips rolled positive shift the torso over the right foot: the left one lifts.
    const double left = lift_rad * std::max(0.0, std::sin(phase));
    const double right = lift_rad * std::max(0.0, -std::sin(phase));
    q[LHipPitch] -= left;
    q[LKneePitch] += 2 * left;
    q[LAnklePitch] -= left;
    q[RHipPitch] -= right;
    q[RKneePitch] += 2 * right;
    q[RAnklePitch] -= right;
    q[LShoulderPitch] += 0.2 * std::sin(phase);
    q[RShoulderPitch] -= 0.2 * std::sin(phase);
    cycle.commands.push_back(q);
  }
  return cycle;
}

// A sensor model to go with it (mu = upright and still, sigma generous): enough for a cycle
// directory, not a fitted model.
inline SensorModel still_sensor_model(int T) {
  SensorModel m;
  for (int t = 0; t < T; ++t) {
    std::array<double, kSensorChannelCount> mu{}, sigma{};
    sigma.fill(1.0);
    mu[kAccZ] = 9.81;
    m.mean.push_back(mu);
    m.sigma.push_back(sigma);
  }
  return m;
}

}  // namespace gaitcoach::testing
