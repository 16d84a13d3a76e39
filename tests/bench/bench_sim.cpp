// Speed of the simulated Nao on Bullet and on MuJoCo: a standing robot's control cycles at 1 and
// 2 ms physics steps, and what each trial pays to set up. Run through scripts/run-benchmarks (`make
// bench`).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "robot/model.hpp"
#include "sim/sim_robot.hpp"
#include "tests/bench/engine_counters.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// The shared directory sits beside the checkout (as for the tests); GAITCOACH_SHARED_DIR in the
// environment points elsewhere.
std::filesystem::path official_urdf() {
  const char* env = std::getenv("GAITCOACH_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env)
          : std::filesystem::path(__FILE__).parent_path() / "../../../shared";
  return shared / "reference/nao_description_v50.urdf";
}

// One iteration = one 20 ms control cycle (read, then write) of a robot standing on carpet.
// Counters: physics steps per wall second, and simulated seconds per wall second.
// The sole contacts in the benchmarks' `sole` argument: 0 pads (the default), 1 multipoint,
// 2 box-floor, 3 corners (Bullet's default box on plane), 4 legacy (the contact before the soles
// were mended).
SoleContact sole_contact(long index) {
  constexpr SoleContact kSoles[] = {SoleContact::kPads, SoleContact::kMultipoint,
                                    SoleContact::kBoxFloor, SoleContact::kCorners,
                                    SoleContact::kLegacy};
  return kSoles[index];
}

// The engine in the `physics` argument: 0 Bullet, 1 MuJoCo.
Physics physics_of(long index) {
  return index == 1 ? Physics::kMujoco : Physics::kBullet;
}

void run_standing(benchmark::State& state, const RobotModel& model) {
  SimConfig config;
  config.physics_dt_s = static_cast<double>(state.range(0)) * 1e-6;
  config.sole.contact = sole_contact(state.range(1));
  config.physics = physics_of(state.range(2));
  // A step past 1 ms with the servo damping that holds it still (docs/simulation.md).
  if (config.physics_dt_s > 0.0011) config.servo.damping = ServoDamping::kImplicit;
  state.SetLabel(std::string(physics_name(config.physics)) + " " +
                 sole_contact_name(config.sole.contact) + " " +
                 servo_damping_name(config.servo.damping));
  const std::unique_ptr<SimulatedRobot> robot_ptr = make_sim_robot(model, config);
  SimulatedRobot& robot = *robot_ptr;
  const JointCommand command = testing::standing_command();
  // Let the robot settle on the carpet first: contact at rest is what trials mostly see.
  for (int k = 0; k < 25; ++k) {
    robot.read();
    robot.write(command);
  }
  const long steps_before = robot.physics_steps();
  const double time_before_s = robot.ground_truth().time_s;
  const bench::EngineCounters engine(robot);
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot.read());
    robot.write(command);
  }
  engine.report(state);
  const GroundTruth truth = robot.ground_truth();
  if (truth.fallen) {
    state.SkipWithError("the robot fell: the numbers would not be standing speed");
    return;
  }
  state.counters["steps_per_second"] = benchmark::Counter(
      static_cast<double>(robot.physics_steps() - steps_before), benchmark::Counter::kIsRate);
  state.counters["real_time_factor"] =
      benchmark::Counter(truth.time_s - time_before_s, benchmark::Counter::kIsRate);
}

void BM_StandControlCycle(benchmark::State& state) {
  run_standing(state, builtin_nao_model());
}
// Physics step in microseconds: 1 ms (the default) and 2 ms (with the implicit servo damping);
// each sole contact at 1 ms on Bullet; MuJoCo with the pads at both steps.
BENCHMARK(BM_StandControlCycle)
    ->ArgNames({"physics_dt_us", "sole", "physics"})
    ->Args({1000, 0, 0})
    ->Args({1000, 0, 1})
    ->Args({1000, 1, 0})
    ->Args({1000, 2, 0})
    ->Args({1000, 3, 0})
    ->Args({1000, 4, 0})
    ->Args({2000, 0, 0})
    ->Args({2000, 0, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_StandControlCycleOfficialUrdf(benchmark::State& state) {
  const auto path = official_urdf();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no official URDF in the shared directory");
    for (auto _ : state) {
    }
    return;
  }
  LoadOptions options;
  options.collision = CollisionMode::kPrimitives;
  run_standing(state, load_urdf_file(path, options));
}
BENCHMARK(BM_StandControlCycleOfficialUrdf)
    ->ArgNames({"physics_dt_us", "sole", "physics"})
    ->Args({1000, 0, 0})
    ->Args({1000, 3, 0})
    ->Args({1000, 0, 1})
    ->Unit(benchmark::kMicrosecond);

// What each seeded trial pays before its first cycle: the articulation and the Bullet world, or
// the MJCF compiled by MuJoCo.
void BM_SimRobotConstruct(benchmark::State& state) {
  const RobotModel& model = builtin_nao_model();
  SimConfig config;
  config.physics = physics_of(state.range(0));
  state.SetLabel(physics_name(config.physics));
  for (auto _ : state) {
    const auto robot = make_sim_robot(model, config);
    benchmark::DoNotOptimize(robot->total_mass_kg());
  }
}
BENCHMARK(BM_SimRobotConstruct)->ArgName("physics")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Parsing gaitcoach's own URDF (urdfdom), once per process.
void BM_LoadBuiltinUrdf(benchmark::State& state) {
  const std::string& xml = builtin_nao_urdf();
  for (auto _ : state) {
    RobotModel model = load_urdf_string(xml, "builtin:nao.urdf", {});
    benchmark::DoNotOptimize(model.links.data());
  }
}
BENCHMARK(BM_LoadBuiltinUrdf)->Unit(benchmark::kMicrosecond);

// The ground truth the evaluation harness and the teacher read every cycle.
void BM_GroundTruth(benchmark::State& state) {
  SimRobot robot(builtin_nao_model(), SimConfig{});
  robot.read();
  robot.write(testing::standing_command());
  for (auto _ : state) benchmark::DoNotOptimize(robot.ground_truth());
}
BENCHMARK(BM_GroundTruth);

}  // namespace
}  // namespace gaitcoach

BENCHMARK_MAIN();
