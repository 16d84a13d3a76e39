#pragma once

#include "controller/cycle/walk_cycle.hpp"
#include "robot/joints.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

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

}  // namespace gaitcoach::testing
