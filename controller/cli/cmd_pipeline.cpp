#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/study/pipeline.hpp"

namespace gaitcoach::cli {
namespace {

// The shard flags the pipeline takes: all but --shard, since the pipeline runs its shards itself.
std::vector<FlagSpec> pipeline_shard_flags() {
  std::vector<FlagSpec> flags;
  for (auto& f : shard_flags()) {
    if (f.name != "shard") flags.push_back(f);
  }
  return flags;
}

// The pipeline's evaluation stages as shards: each stage's trials run as `gaitcoach evaluate
// --shard K/N` processes, through --executor, with the flags that give the stage's trials, the
// pipeline's own model, simulation and shard flags, and --expect-policy (a shard that would build
// another policy than the stage's refuses to run); they are gathered into the stage's journal, from
// which the pipeline writes the stage's output as it does without shards.
EvaluationShards evaluation_shards(const Args& pipeline_args, const std::string& run_time) {
  std::set<std::string> passed_on;
  for (const auto& f : model_flags()) passed_on.insert(f.name);
  for (const auto& f : sim_flags()) passed_on.insert(f.name);
  for (const auto& f : pipeline_shard_flags()) passed_on.insert(f.name);
  std::vector<std::string> leave_out;
  for (const auto& f : pipeline_command().flags) {
    if (passed_on.count(f.name) == 0) leave_out.push_back(f.name);
  }
  const std::vector<std::string> forwarded = pipeline_args.given(leave_out);
  EvaluationShards shards;
  shards.gather = [forwarded, run_time](const EvaluationStage& stage) {
    std::vector<std::string> argv = stage.evaluate_flags;
    argv.insert(argv.end(), forwarded.begin(), forwarded.end());
    argv.push_back("--threads=" + std::to_string(stage.threads));
    argv.push_back("--expect-policy=" + config_hash(stage.policy.dump()));
    argv.push_back("--out=" + stage.out.string());
    const Command evaluate = evaluate_command();
    Args args(evaluate.name, evaluate.flags);
    args.parse(argv);
    const ShardOptions options = read_shard_options(args, stage.trials);
    std::filesystem::create_directories(stage.out);
    std::unique_ptr<RunJournal> journal =
        open_journal(args, stage.out, run_time, output_neutral_flags());
    std::cerr << "pipeline: evaluations/" << stage.label << ": " << options.shards
              << " shards through --executor " << options.executor << "\n";
    run_shards(args, options, stage.out, *journal,
               ShardCost{stage.trials, 1, stage.max_time_s, stage.threads});
    return journal;
  };
  shards.clean = [](const std::filesystem::path& out) {
    remove_shard_journals(out);
    std::error_code ec;
    std::filesystem::remove_all(out / RunJournal::kFolder, ec);
  };
  return shards;
}

int run_pipeline_command(const Args& args) {
  PipelineOptions o;
  if (args.has("quick")) o.apply_quick();
  o.out = args.str("out");
  o.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  o.threads = static_cast<int>(args.integer("threads", 1, 256));
  o.speed_mps = args.positive("speed");
  if (args.has("trials")) o.evaluation_trials = static_cast<int>(args.integer("trials", 1, 10000));
  if (args.has("course")) o.course_m = args.positive("course");
  if (args.has("db")) o.db = args.str("db");
  if (args.has("tuning-seed")) {
    o.tuning_seed = static_cast<std::uint64_t>(args.integer("tuning-seed", 0, 2147483647L));
  }
  if (args.has("tuning-trials")) {
    o.tuning_trials = static_cast<int>(args.integer("tuning-trials", 1, 10000));
  }
  if (args.has("evaluation-seed")) {
    o.evaluation_seed = static_cast<std::uint64_t>(args.integer("evaluation-seed", 0, 2147483647L));
  }
  pipeline_seeds(o);  // overlapping ranges are refused before the model is loaded
  o.uncertainty = args.declared("uncertainty") ? args.str("uncertainty") : "default";
  o.run_time = iso_now();
  // Refused before any work: too many shards, an unknown executor.
  if (read_shard_options(args, o.evaluation_trials).gathers()) {
    o.shards = evaluation_shards(args, o.run_time);
  }
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  o.physics_dt_s = config.physics_dt_s;
  o.control_dt_s = config.control_dt_s;
  o.physics = physics_name(config.physics);
  o.servo_damping = servo_damping_name(config.servo.damping);
  o.solver_iterations = config.solver_iterations;
  const auto summary = run_pipeline(o, sim_factory(model, config), [](const std::string& line) {
    std::cerr << "pipeline: " << line << "\n";
  });
  // The policy column as wide as the longest label.
  int width = 6;
  for (const auto& p : summary["policies"]) {
    width = std::max(width, static_cast<int>(p["label"].get<std::string>().size()));
  }
  char line[512];
  std::snprintf(line, sizeof line, "%-*s engine  trials  median_cm  min_cm  max_cm  finished\n",
                width, "policy");
  std::cout << line;
  for (const auto& p : summary["policies"]) {
    std::snprintf(line, sizeof line, "%-*s %-7s %6d %10.1f %7.1f %7.1f %9d\n", width,
                  p["label"].get<std::string>().c_str(), p["engine"].get<std::string>().c_str(),
                  p["trials"].get<int>(), p["median_cm"].get<double>(), p["min_cm"].get<double>(),
                  p["max_cm"].get<double>(), p["finished"].get<int>());
    std::cout << line;
  }
  std::cout << "wrote " << (o.out / "summary.json").string() << "\n";
  return 0;
}

}  // namespace

Command pipeline_command() {
  Command c;
  c.name = "pipeline";
  c.summary =
      "run the papers' whole study unattended: record, capture, advise, demonstrate, train, "
      "evaluate";
  c.usage = "--out DIR [--quick] [--seed S] [--threads N] [--shards N [--executor local|slurm]]";
  c.description =
      "Records both walk engines, captures their walk cycles, lets the synthetic teacher advise\n"
      "and correct the ZMP cycle, learns the correction policies, and evaluates every policy\n"
      "with the same seeds on the course. Every choice (advice, the smoothing window, the\n"
      "sensor-joint interval, the hand-tuned A and B) is made on the tuning seeds, every reported\n"
      "evaluation on the evaluation seeds (docs/deviations.md). Writes every artefact under DIR\n"
      "and DIR/summary.json, with tuning_seeds and evaluation_seeds.\n"
      "With --shards N each evaluation's trials are cut into N ranges of seeds, run as\n"
      "`gaitcoach evaluate --shard K/N` processes (--executor local) or one Slurm job array per\n"
      "evaluation (--executor slurm), and gathered into the same files, byte for byte.";
  c.flags = {{"out", "DIR", "where everything goes", ""},
             {"quick", "", "a smoke run of a few minutes (fewer trials, a 2 m course)", ""},
             {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
             {"speed", "V", "walking speed of the engines in m/s", "0.1"},
             {"trials", "N", "evaluation trials per policy (default 10, 3 with --quick)", ""},
             {"course", "M", "course length in metres (default 11.3, 2 with --quick)", ""},
             {"db", "PATH", "results history (default DIR/gaitcoach.db)", ""},
             {"tuning-seed", "S",
              "first tuning seed: advice and every tuned choice (window, interval, hand-tuned A "
              "and B) run on S, S+1, ... (default seed + 2000)",
              ""},
             {"tuning-trials", "N", "trials per tune candidate (default 10, 2 with --quick)", ""},
             {"evaluation-seed", "S",
              "first evaluation seed: every reported policy runs on S, S+1, ... (default seed + "
              "1000); refused when it overlaps the tuning, walk or demonstration seeds",
              ""}};
  append(c.flags, pipeline_shard_flags());
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_pipeline_command;
  return c;
}

}  // namespace gaitcoach::cli
