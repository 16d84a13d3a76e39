#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "controller/uses.hpp"
#include "robot/io/run_journal.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// One of the pipeline's evaluation stages as `gaitcoach evaluate` would run it: what running its
// trials elsewhere (as shards, `pipeline --shards N --executor slurm`) needs.
struct EvaluationStage {
  std::string label;                        // e.g. "zmp-closed-loop"
  std::filesystem::path out;                // its folder, OUT/evaluations/LABEL
  std::vector<std::string> evaluate_flags;  // "--cycle=...", "--policy=...": the same trials
  nlohmann::json policy;                    // the stage's policy, as it describes itself
  int trials = 0;
  double max_time_s = 0.0;
  int threads = 1;
};

// Where a pipeline's evaluation trials run when not in its own process: `gather` runs a stage's
// trials and returns the run journal that holds every one of them (the stage's output is then
// written from it, exactly as it is without shards); `clean` removes that journal's and the
// shards' bookkeeping from the stage's folder once its output is written.
struct EvaluationShards {
  std::function<std::unique_ptr<RunJournal>(const EvaluationStage&)> gather;
  std::function<void(const std::filesystem::path&)> clean;
};

// The papers' study from nothing, unattended (docs/pipeline.md):
//   1. record both engines' walks (zmp: the papers' W2, sine: W1),
//   2. capture both cycles (phase 1),
//   3. advise the ZMP cycle with the synthetic teacher (phase 2),
//   4. demonstrate corrections on the advised cycle, select good examples, train (phase 3),
//   5. evaluate every policy with the same seeds on the course.
// Everything it makes goes under `out`; `summary.json` lists every policy's distances.
struct PipelineOptions {
  std::filesystem::path out;
  std::uint64_t seed = 1;
  int threads = 1;
  bool quick = false;  // a smoke run of a few minutes: fewer trials, a shorter course
  double speed_mps = 0.1;
  int walk_trials = 10;
  double walk_distance_m = 3.0;
  int evaluation_trials = 10;
  double course_m = 11.3;
  double demonstration_minutes = 18.0;
  int demonstration_sessions = 2;
  int advice_rounds = 6;
  int advice_trials = 5;
  // The seed ranges (docs/deviations.md, "Seeds"): advice and every tuned choice on
  // [tuning_seed, tuning_seed + max(tuning_trials, advice_trials) - 1], every reported
  // evaluation on [evaluation_seed, evaluation_seed + evaluation_trials - 1]; nullopt: seed + 2000
  // and seed + 1000. An evaluation range that overlaps the walks', the tuning's or the
  // demonstrations' seeds is refused.
  std::optional<std::uint64_t> tuning_seed;
  int tuning_trials = 10;
  std::optional<std::uint64_t> evaluation_seed;
  std::string uncertainty = "default";            // recorded with the results
  std::string db;                                 // results history; empty: OUT/gaitcoach.db
  std::string run_time = "1970-01-01T00:00:00Z";  // ISO-8601, for the results history only
  // The simulation's steps, recorded in every evaluation.json as `evaluate` records them (so
  // that `compare` can refuse to pair evaluations of other steps); nothing when not given.
  std::optional<double> physics_dt_s;
  std::optional<double> control_dt_s;
  // The physics engine's name ("bullet", "mujoco"), recorded in summary.json and in every
  // evaluation.json, so that a report or `film` re-simulates a trial on the engine that ran it.
  std::string physics = "bullet";
  std::string servo_damping = "explicit";  // the servo law's damping (sim::ServoDamping), likewise
  int solver_iterations = 10;              // Bullet's solver iterations, likewise
  // Empty: every evaluation's trials run in this process.
  std::optional<EvaluationShards> shards;
  void apply_quick();
};

// The pipeline's seed ranges, each [first, last]. Throws InputError when the evaluation's
// overlaps the walks' or the tuning's, or holds the demonstrations' first seed.
struct PipelineSeeds {
  std::pair<std::uint64_t, std::uint64_t> walks, tuning, evaluation;
  std::uint64_t demonstrations = 0;  // the first; a run takes the next
};
PipelineSeeds pipeline_seeds(const PipelineOptions& options);

// Runs the pipeline; `log` receives one line per stage. Returns the summary written to
// OUT/summary.json.
nlohmann::ordered_json run_pipeline(const PipelineOptions& options, const RobotFactory& factory,
                                    const std::function<void(const std::string&)>& log);

}  // namespace gaitcoach::controller
