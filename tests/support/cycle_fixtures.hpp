#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/walk/gait_common.hpp"
#include "robot/joints.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/uses.hpp"

// The walk cycles and sensor models tests and benchmarks build by hand, in one place.

namespace gaitcoach::testing {

// The highest stiffness of a command's joints.
inline double max_stiffness(const JointCommand& c) {
  return *std::max_element(c.stiffness.begin(), c.stiffness.end());
}

// The simulation's standing posture at full stiffness.
inline JointCommand standing_command() {
  JointCommand c;
  c.position_rad = SimRobot::standing_posture();
  c.stiffness.fill(1.0);
  return c;
}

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

// Legs bent at the knee by knee_rad, hip and ankle sharing the bend, arms down.
inline JointArray<double> bent_legs(double knee_rad) {
  JointArray<double> q{};
  q[LHipPitch] = q[RHipPitch] = -knee_rad / 2;
  q[LKneePitch] = q[RKneePitch] = knee_rad;
  q[LAnklePitch] = q[RAnklePitch] = -knee_rad / 2;
  q[LShoulderPitch] = q[RShoulderPitch] = 1.4;
  return q;
}

// Four timesteps of timestep_s knee bends 0.6, 0.7, 0.8, 0.7 rad: at a robot's own period,
// playback gives wc(t) itself.
inline WalkCycle tiny_cycle(double timestep_s) {
  WalkCycle c;
  c.timestep_s = timestep_s;
  for (double knee : {0.6, 0.7, 0.8, 0.7}) c.commands.push_back(bent_legs(knee));
  return c;
}

// The stepping cycle with a still sensor model, saved as BASE/cycle: a cycle directory for the
// tests that run the binary.
inline std::filesystem::path save_stepping_cycle(const std::filesystem::path& base, int T = 50) {
  CycleDirectory c;
  c.cycle = stepping_cycle(T);
  c.sensors = still_sensor_model(c.cycle.T());
  c.info = {{"engine", "stepping (test)"}};
  save_cycle_directory(base / "cycle", c);
  return base / "cycle";
}

// The stepping cycle leaning forward, which falls within a second, saved as BASE/NAME.
inline std::filesystem::path save_tipping_cycle(const std::filesystem::path& base,
                                                const std::string& name = "tip") {
  CycleDirectory c;
  c.cycle = stepping_cycle();
  for (auto& q : c.cycle.commands) q[LHipPitch] -= 0.9, q[RHipPitch] -= 0.9;
  c.sensors = still_sensor_model(c.cycle.T());
  c.info = {{"engine", "tipping (test)"}};
  save_cycle_directory(base / name, c);
  return base / name;
}

// A nightly matrix that runs in seconds: BASE/nightly.yaml, two open-loop cells of three trials
// on a 0.5 m course of the tipping cycle (saved as BASE/tip), `a` in a perfect world from seed 1,
// `b` in the default world from `b_seed`. Returns the file.
inline std::filesystem::path save_tipping_matrix(const std::filesystem::path& base,
                                                 int b_seed = 1) {
  save_tipping_cycle(base);
  std::ofstream(base / "nightly.yaml")
      << "cells:\n"
         "  - {name: a, cycle: tip, policy: open-loop, uncertainty: none, trials: 3, course_m: "
         "0.5, seed: 1}\n"
         "  - {name: b, cycle: tip, policy: open-loop, uncertainty: default, trials: 3, "
         "course_m: 0.5, seed: "
      << b_seed << "}\n";
  return base / "nightly.yaml";
}

// A stepping_cycle() with a still sensor model saved as a cycle directory in `dir`.
inline std::filesystem::path write_stepping_cycle(const std::filesystem::path& dir) {
  CycleDirectory c;
  c.cycle = stepping_cycle();
  c.sensors = still_sensor_model(c.cycle.T());
  c.info = {{"engine", "stepping (test)"}};
  save_cycle_directory(dir, c);
  return dir;
}

}  // namespace gaitcoach::testing
