#include <unistd.h>

#include <iostream>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/policy_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/evaluation/tune.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/trial_set_output.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::cli {
namespace {

int run_tune_command(const Args& args) {
  const std::filesystem::path cycle_dir = args.str("cycle");
  if (cycle_dir.empty()) throw InputError("gaitcoach tune: --cycle CYCLE_DIR is required");
  const std::filesystem::path out = args.str("out");
  if (out.empty()) throw InputError("gaitcoach tune: --out DIR is required");
  TuneSpec spec;
  spec.policy = args.str("policy");
  if (spec.policy.empty()) throw InputError("gaitcoach tune: --policy NAME is required");
  if (const auto p = args.maybe("policy-dir")) spec.policy_dir = *p;
  // Every --param is read before anything is loaded: a bad one costs nothing.
  for (const auto& text : args.all("param")) {
    spec.parameters.push_back(parse_tune_parameter(spec.policy, text));
    for (std::size_t i = 0; i + 1 < spec.parameters.size(); ++i) {
      if (spec.parameters[i].name == spec.parameters.back().name) {
        throw InputError("--param " + spec.parameters.back().name +
                         " is given twice (give all its values in one)");
      }
    }
  }
  if (spec.parameters.empty()) {
    throw InputError("gaitcoach tune: give at least one --param NAME=V1,V2,...");
  }
  read_policy_additions(args, spec.policy, spec.base);
  spec.search = tune_search_from_string(args.choice("search", {"grid", "coordinate"}));
  spec.passes = static_cast<int>(args.integer("passes", 1, 100));
  spec.evaluation.trials = static_cast<int>(args.integer("trials", 1, 100000));
  spec.evaluation.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  spec.evaluation.course_m = args.positive("course");
  spec.evaluation.threads = static_cast<int>(args.integer("threads", 1, 256));
  spec.evaluation.max_time_s = args.positive("max-seconds");
  if (const auto e = args.maybe("evaluation-seeds")) {
    spec.evaluation_seeds = parse_seed_range(*e, "--evaluation-seeds");
  }
  const ShardOptions shards = read_shard_options(args, spec.evaluation.trials);
  if ((shards.shard || shards.gathers()) && spec.search != TuneSearch::kGrid) {
    throw InputError(
        "--shards and --shard need --search grid: a coordinate search chooses its "
        "next candidate from the trials of the last");
  }
  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  const auto row_prefix = [](std::size_t row) {
    char prefix[32];
    std::snprintf(prefix, sizeof prefix, "row_%03zu_", row);
    return std::string(prefix);
  };
  if (shards.shard) {
    // One shard: its range of every candidate's trials, kept in out/.shards/K/; no tune.json.
    const std::unique_ptr<RunJournal> journal =
        open_shard_journal(args, out, *shards.shard, iso_now());
    if (!shard_done(*journal)) {
      ShardTrialStores stores(*journal, *shards.shard, next_shard_attempt(*journal));
      spec.row_store = [&](std::size_t row) {
        return stores.add(row_prefix(row), spec.evaluation.trials);
      };
      run_tune(cycle, sim_factory(model, config), spec, {});
      mark_shard_done(*journal, *shards.shard);
    }
    say_shard_done(*shards.shard, out);
    return 0;
  }
  // Every candidate's trials are kept as they end; --resume runs only those missing.
  const std::unique_ptr<RunJournal> journal =
      open_journal(args, out, iso_now(), output_neutral_flags());
  if (journal->finished()) {
    std::cout << out.string() << " holds this tune finished already: nothing to resume\n";
    return 0;
  }
  if (shards.gathers()) {
    int candidates = 1;
    for (const auto& p : spec.parameters) candidates *= static_cast<int>(p.values.size());
    run_shards(args, shards, out, *journal,
               ShardCost{spec.evaluation.trials, candidates, spec.evaluation.max_time_s,
                         spec.evaluation.threads});
  }
  std::vector<std::unique_ptr<JournalTrialStore>> stores;
  spec.row_store = [&](std::size_t row) {
    stores.push_back(std::make_unique<JournalTrialStore>(*journal, row_prefix(row)));
    return stores.back().get();
  };
  const TuneResult result =
      run_tune(cycle, sim_factory(model, config), spec,
               [](const std::string& line) { std::cerr << "tune: " << line << "\n"; });
  if (journal->resumed()) {
    int kept = 0;
    for (const auto& s : stores) kept += s->kept_count();
    std::cerr << "resumed " << out.string() << ": " << kept << " of "
              << stores.size() * static_cast<std::size_t>(spec.evaluation.trials)
              << " trials kept by the killed run\n";
  }
  nlohmann::ordered_json extra;
  extra["cycle"] = cycle_dir.string();
  extra["uncertainty"] = args.declared("uncertainty") ? args.str("uncertainty") : "default";
  const nlohmann::json settings = simulator_settings(config);
  for (const auto& [key, value] : settings.items()) extra[key] = value;
  extra["gaitcoach"] = version();
  extra["commit"] = git_commit();
  std::filesystem::create_directories(out);
  write_file_atomic(out / "tune.json", to_json(result, spec, extra).dump(2) + "\n");
  journal->finish(nlohmann::json::object());
  remove_shard_journals(out);

  const TuneRow& c = result.rows[result.chosen];
  std::cout << "tuned " << spec.policy << " on seeds " << result.tuning_seeds.first << "-"
            << result.tuning_seeds.second << " (" << to_string(spec.search) << " search, "
            << result.rows.size() << " candidates; " << kTuneObjective << "):";
  for (const auto& [name, v] : c.values) std::cout << " " << name << "=" << format_number(v);
  std::cout << ", median " << c.summary.median_cm << " cm, " << c.summary.finished << "/"
            << c.summary.trials << " finished; wrote " << (out / "tune.json").string() << "\n";
  return 0;
}

}  // namespace

Command tune_command() {
  Command c;
  c.name = "tune";
  c.summary =
      "choose a policy's parameters on tuning seeds (writes tune.json for evaluate --tuned)";
  c.usage =
      "--cycle CYCLE_DIR --policy NAME [--policy-dir DIR] --param NAME=V1,V2,... [--param ...] "
      "--trials N --seed S --out DIR";
  c.description =
      "Evaluates every candidate (a grid of the --param values, or a coordinate search) on the\n"
      "same seeded trials S, S+1, ..., S+N-1, the tuning seeds, and chooses the candidate that\n"
      "finished most trials, then the one with the highest median distance (a tie goes to the\n"
      "candidate evaluated first). Writes DIR/tune.json with every candidate's distances and the\n"
      "choice; `gaitcoach evaluate --tuned DIR` evaluates the choice, and refuses evaluation "
      "seeds\n"
      "that overlap the tuning seeds. Parameters: closed-loop K, smoothing_window (refits the\n"
      "policy on its demonstrations re-smoothed), sigma_floor, correction_rate_mm_per_s,\n"
      "bandwidth (the Gaussian kernel's); sensor-joint correction_interval; hand-tuned a_roll,\n"
      "b_roll_rad, a_pitch, b_pitch_rad. Every trial is kept as it ends (DIR/.resume/): a killed\n"
      "tune given again with --resume runs only the trials missing there. With --shards N (grid\n"
      "search) every candidate's trials are cut into N ranges of seeds, run apart (--executor\n"
      "local or slurm) and gathered into the same tune.json.";
  c.flags = {
      {"cycle", "CYCLE_DIR", "a cycle directory", ""},
      {"policy", "NAME", "the policy to tune (as evaluate's --policy)", ""},
      {"policy-dir", "DIR", "the learned policy (the closed-loop policies, sensor-joint)", ""},
      {"param", "NAME=V1,V2,...", "a parameter and the values to try", "", true},
      {"search", "SEARCH", "grid (every combination) or coordinate (one parameter at a time)",
       "grid"},
      {"passes", "N", "coordinate search: at most this many passes over the parameters", "2"},
      {"trials", "N", "tuning trials per candidate", "10"},
      {"course", "M", "course length in metres", "11.3"},
      {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
      {"max-seconds", "S", "simulated time limit of a trial", "600"},
      {"evaluation-seeds", "FIRST-LAST",
       "seeds an evaluation will report: refused when the tuning seeds overlap them", ""},
      {"out", "DIR", "where tune.json goes", ""},
      resume_flag("candidates' trials")};
  append(c.flags, shard_flags());
  append(c.flags, policy_addition_flags());
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_tune_command;
  return c;
}

}  // namespace gaitcoach::cli
