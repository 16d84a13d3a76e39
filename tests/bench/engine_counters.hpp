#pragma once

#include <benchmark/benchmark.h>

#include <chrono>

#include "sim/simulated_robot.hpp"

namespace gaitcoach::bench {

// The physics engine's own share of a benchmark loop: `engine_share`, the part of the loop's
// wall time spent in the engine's step (Bullet's stepSimulation, MuJoCo's mj_step), and
// `engine_steps_per_second`, the physics steps per CPU second of that share alone: the bare
// engine's rate on the same world, without the servos, sensors, FSRs and controller around it.
class EngineCounters {
 public:
  explicit EngineCounters(const sim::SimulatedRobot& robot)
      : robot_(robot),
        steps_(robot.physics_steps()),
        engine_s_(robot.engine_step_seconds()),
        start_(std::chrono::steady_clock::now()) {}

  void report(benchmark::State& state) const {
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double engine_s = robot_.engine_step_seconds() - engine_s_;
    const auto steps = static_cast<double>(robot_.physics_steps() - steps_);
    const double share = wall_s > 0 ? engine_s / wall_s : 0.0;
    state.counters["engine_share"] = share;
    // Per CPU second as the other rates (a shared machine stretches wall time): the steps over
    // the engine's share of the benchmark's CPU time.
    state.counters["engine_steps_per_second"] =
        benchmark::Counter(share > 0 ? steps / share : 0.0, benchmark::Counter::kIsRate);
  }

 private:
  const sim::SimulatedRobot& robot_;
  long steps_;
  double engine_s_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gaitcoach::bench
