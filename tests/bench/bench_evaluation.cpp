// The evaluation's wall time: 10 open-loop trials of the ZMP engine's captured cycle on the
// papers' 11.3 m course, on 2 threads, in the calibrated uncertainty world (what every policy's
// evaluation in the pipeline costs when the walk falls early). The set-up records and captures
// the cycle once; one iteration is one whole evaluation. Run through scripts/run-benchmarks.
#include <benchmark/benchmark.h>

#include <memory>

#include "controller/capture/capture.hpp"
#include "controller/capture/walk_trials.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/playback/playback.hpp"
#include "robot/model.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

RobotFactory world() {
  return [](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    SimConfig c;
    c.seed = seed;
    c.uncertainty = UncertaintyConfig::defaults();
    return std::make_unique<SimRobot>(builtin_nao_model(), c);
  };
}

const WalkCycle& zmp_cycle() {
  static const WalkCycle cycle = [] {
    WalkTrialSpec spec;
    spec.engine.engine = "zmp";
    spec.engine.speed_mps = 0.1;
    spec.engine.cycle_s = 0.02;
    spec.distance_m = 2.0;
    const auto outcomes = run_walk_trials(world(), spec, {1, 2, 3}, 2);
    std::vector<RecordedTrial> trials;
    for (const auto& o : outcomes) {
      if (o.completed) trials.push_back({"seed " + std::to_string(o.seed), o.record});
    }
    return capture_cycle(trials, CaptureOptions{}).cycle.cycle;
  }();
  return cycle;
}

void BM_EvaluateOpenLoopTenTrials(benchmark::State& state) {
  const OpenLoopPolicy policy(zmp_cycle());
  EvaluationSpec spec;
  spec.trials = 10;
  spec.course_m = 11.3;
  spec.seed = 1001;
  spec.threads = 2;
  spec.record = TrialRecording::kPath;
  double simulated_s = 0.0;
  for (auto _ : state) {
    const EvaluationRun run = evaluate(policy, world(), spec);
    for (const auto& t : run.evaluation.trials) simulated_s += t.time_s;
    benchmark::DoNotOptimize(run);
  }
  state.counters["simulated_s_per_evaluation"] =
      simulated_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_EvaluateOpenLoopTenTrials)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace
}  // namespace gaitcoach

BENCHMARK_MAIN();
