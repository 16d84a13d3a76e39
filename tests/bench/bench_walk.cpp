// Speed of the two walk engines on the simulated Nao, Bullet and MuJoCo: one iteration is one 20 ms
// control cycle of walking (read the sensors, the engine's step, write the command) at 0.1 m/s with
// the default uncertainty. Counters: simulated seconds per wall second (the real-time factor) and
// the engine's own share, in microseconds per control cycle. Run through scripts/run-benchmarks.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "controller/walk/walk_engine.hpp"
#include "robot/model.hpp"
#include "sim/sim_robot.hpp"
#include "tests/bench/engine_counters.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// The benchmark's arguments: the physics step in microseconds (past 1 ms with the implicit servo
// damping); sole 0 pads (the default sole
// contact), 4 legacy (the contact before the soles were mended), as in bench_sim; physics 0
// Bullet, 1 MuJoCo.
void run_walking(benchmark::State& state, const std::string& engine_name) {
  SimConfig config;
  config.seed = 1;
  config.physics_dt_s = static_cast<double>(state.range(0)) * 1e-6;
  config.sole.contact = state.range(1) == 0 ? SoleContact::kPads : SoleContact::kLegacy;
  config.physics = state.range(2) == 1 ? Physics::kMujoco : Physics::kBullet;
  // A step past 1 ms with the servo damping that holds it still (docs/simulation.md).
  if (config.physics_dt_s > 0.0011) config.servo.damping = ServoDamping::kImplicit;
  state.SetLabel(std::string(physics_name(config.physics)) + " " +
                 sole_contact_name(config.sole.contact) + " " +
                 servo_damping_name(config.servo.damping));
  const std::unique_ptr<SimulatedRobot> robot_ptr = make_sim_robot(builtin_nao_model(), config);
  SimulatedRobot& robot = *robot_ptr;
  WalkEngineOptions options;
  options.engine = engine_name;
  options.speed_mps = 0.1;
  options.cycle_s = robot.cycle_s();
  const auto engine = make_walk_engine(options);
  // Past the start from standing: the benchmark times steady walking.
  for (int k = 0; k < 150; ++k) robot.write(engine->step(robot.read()));
  const double time_before_s = robot.ground_truth().time_s;
  std::chrono::nanoseconds in_engine{0};
  long cycles = 0;
  const bench::EngineCounters physics(robot);
  for (auto _ : state) {
    const SensorFrame frame = robot.read();
    const auto t0 = std::chrono::steady_clock::now();
    const JointCommand command = engine->step(frame);
    in_engine += std::chrono::steady_clock::now() - t0;
    robot.write(command);
    ++cycles;
  }
  physics.report(state);
  const GroundTruth truth = robot.ground_truth();
  if (truth.fallen) {
    state.SkipWithError("the robot fell: the numbers would not be walking speed");
    return;
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(truth.time_s - time_before_s, benchmark::Counter::kIsRate);
  state.counters["engine_us_per_cycle"] =
      1e-3 * static_cast<double>(in_engine.count()) / static_cast<double>(std::max(1L, cycles));
}

void BM_WalkControlCycle_Zmp(benchmark::State& state) {
  run_walking(state, "zmp");
}
void BM_WalkControlCycle_Sine(benchmark::State& state) {
  run_walking(state, "sine");
}
// Both engines' rows: Bullet at 1 and 2 ms, the legacy contact, MuJoCo at 1 and 2 ms.
void walking_rows(benchmark::internal::Benchmark* b) {
  b->ArgNames({"physics_dt_us", "sole", "physics"})
      ->Args({1000, 0, 0})
      ->Args({2000, 0, 0})
      ->Args({1000, 4, 0})
      ->Args({1000, 0, 1})
      ->Args({2000, 0, 1})
      ->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_WalkControlCycle_Zmp)->Apply(walking_rows);
BENCHMARK(BM_WalkControlCycle_Sine)->Apply(walking_rows);

}  // namespace
}  // namespace gaitcoach

BENCHMARK_MAIN();
