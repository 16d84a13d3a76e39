// What gathering shards costs (`evaluate --shards N`): 1 000 trials kept in N shards' journals
// adopted into the run's journal, read back and written as trials.csv and evaluation.json, the
// files and work of the gathering run but the history row. One iteration is one whole gathering.
// Each trial's entry is the one JournalTrialStore keeps; with `path` recording each also has
// its torso path CSV (a trial of about 60 simulated seconds, every 5th cycle: 600 rows).
// Run through scripts/run-benchmarks.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "controller/study/trial_set_output.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/io/run_journal.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

constexpr int kTrials = 1000;

EvaluatedTrial trial(std::size_t i, TrialRecording recording) {
  EvaluatedTrial t;
  t.result.seed = 1001 + i;
  t.result.distance_cm = 123.456 + static_cast<double>(i);
  t.result.fell = true;
  t.result.time_s = 61.2;
  t.result.fall_direction = FallDirection::kForward;
  t.result.control_cycles = 3060;
  t.recording = recording;
  if (recording == TrialRecording::kPath) {
    for (int c = 0; c < 600; ++c) {
      TrialRecord r;
      r.cycle = 5 * c;
      r.time_s = 0.1 * c;
      Observation seen;
      seen.time_s = r.time_s;
      seen.torso_position_m = {0.001 * c, 0.0002 * c, 0.33};
      r.seen = seen;
      t.record.push_back(r);
    }
  }
  return t;
}

// N shards' journals holding kTrials trials between them, made once per (N, recording).
fs::path shards_folder(int shards, TrialRecording recording) {
  const fs::path base = fs::temp_directory_path() /
                        ("gaitcoach-bench-shards-" + std::to_string(::getpid())) /
                        (std::to_string(shards) + (recording == TrialRecording::kPath ? "p" : "n"));
  if (fs::exists(base)) return base;
  for (int k = 0; k < shards; ++k) {
    RunJournal journal(base / std::to_string(k), "evaluate", nlohmann::json::object(), "t", false);
    JournalTrialStore store(journal);
    for (std::size_t i = static_cast<std::size_t>(k) * kTrials / shards;
         i < static_cast<std::size_t>(k + 1) * kTrials / shards; ++i) {
      store.keep(i, trial(i, recording));
    }
  }
  return base;
}

void BM_GatherThousandTrials(benchmark::State& state) {
  const int shards = static_cast<int>(state.range(0));
  const auto recording = state.range(1) != 0 ? TrialRecording::kPath : TrialRecording::kNone;
  const fs::path folder = shards_folder(shards, recording);
  const fs::path out = folder.parent_path() / "out";
  for (auto _ : state) {
    RunJournal journal(out, "evaluate", nlohmann::json::object(), "t", false);
    for (int k = 0; k < shards; ++k) {
      const RunJournal shard(folder / std::to_string(k), "evaluate", nlohmann::json::object(), "t",
                             true);
      journal.adopt(shard);
    }
    JournalTrialStore store(journal);
    Evaluation e;
    e.policy = "open-loop";
    e.course_cm = 1130.0;
    for (std::size_t i = 0; i < kTrials; ++i) e.trials.push_back(store.kept(i)->result);
    write_evaluation(out, e, nlohmann::json::object());
    benchmark::DoNotOptimize(e);
  }
  state.counters["trials"] = kTrials;
}
BENCHMARK(BM_GatherThousandTrials)
    ->ArgNames({"shards", "path_csv"})
    ->Args({1, 0})
    ->Args({10, 0})
    ->Args({100, 0})
    ->Args({10, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace gaitcoach

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ignored;
  std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                  ("gaitcoach-bench-shards-" + std::to_string(::getpid())),
                              ignored);
  return 0;
}
