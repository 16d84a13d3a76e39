// The learned correction policy's cost per query: one LWR correction C(t, S) over the
// demonstrations at cycle position t, as Algorithm 1 asks it every control cycle where the gate
// fires. Run through scripts/run-benchmarks (`make bench`).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "controller/policy/lwr_policy.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr int kT = 50;  // the ZMP cycle's length at 20 ms

// `points` seeded demonstrations spread evenly over the cycle, readings and corrections of the
// size the simulated teacher records.
std::vector<Demonstration> demonstrations(int points) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> acc(0.0, 1.0), mm(0.0, 8.0);
  std::vector<Demonstration> d(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    auto& p = d[static_cast<std::size_t>(i)];
    p.t = i % kT;
    p.sensors = {acc(rng), acc(rng)};
    p.correction = {mm(rng), mm(rng), mm(rng), mm(rng)};
  }
  return d;
}

// One iteration = one query. Arg: demonstration points (the RoboCup paper kept 19 428), at 1x,
// 10x and 100x of 2 000 for the growth table of docs/performance.md, and a pipeline run's 53 014.
void BM_LwrQuery(benchmark::State& state) {
  const LwrPolicy policy(kT, demonstrations(static_cast<int>(state.range(0))));
  std::mt19937_64 rng(11);
  std::normal_distribution<double> acc(0.0, 1.0);
  int t = 0;
  for (auto _ : state) {
    const FootCorrection c = policy.correction(t, {acc(rng), acc(rng)});
    benchmark::DoNotOptimize(c);
    t = (t + 1) % kT;
  }
  state.counters["points"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_LwrQuery)
    ->Arg(2000)
    ->Arg(20000)
    ->Arg(53014)
    ->Arg(200000)
    ->Unit(benchmark::kMicrosecond);

// The same query answered by a local line (closed-loop-linear): a 3x3 weighted least-squares
// fit over the same weights.
void BM_LwrLinearQuery(benchmark::State& state) {
  const LwrPolicy policy(kT, demonstrations(static_cast<int>(state.range(0))));
  std::mt19937_64 rng(11);
  std::normal_distribution<double> acc(0.0, 1.0);
  int t = 0;
  for (auto _ : state) {
    const FootCorrection c = policy.linear_correction(t, {acc(rng), acc(rng)});
    benchmark::DoNotOptimize(c);
    t = (t + 1) % kT;
  }
  state.counters["points"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_LwrLinearQuery)->Arg(20000)->Unit(benchmark::kMicrosecond);

// Fitting the policy (covariance, whitening, buckets) on the same points, at 1x, 10x and 100x.
void BM_LwrFit(benchmark::State& state) {
  const auto d = demonstrations(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    LwrPolicy policy(kT, d);
    benchmark::DoNotOptimize(policy);
  }
}
BENCHMARK(BM_LwrFit)->Arg(2000)->Arg(20000)->Arg(200000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gaitcoach

BENCHMARK_MAIN();
