#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/regress/regress.hpp"
#include "controller/regress/regress_output.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/trial_set_output.hpp"
#include "reports/detection_power.hpp"
#include "reports/junit_xml.hpp"
#include "robot/error.hpp"
#include "robot/io/formatted.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {
namespace {

namespace fs = std::filesystem;

// A bad output path fails before the cells run, not after hours of simulation.
void check_writable_parent(const fs::path& file, const char* flag) {
  const fs::path parent = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (!fs::is_directory(parent)) {
    throw InputError(std::string("--") + flag + " " + file.string() + ": the directory '" +
                     parent.string() + "' does not exist");
  }
  if (access(parent.c_str(), W_OK) != 0) {
    throw InputError(std::string("--") + flag + " " + file.string() + ": the directory '" +
                     parent.string() + "' is not writable");
  }
}

// The folder --out names is made only when the results are written, so that bad input leaves
// none behind; until then its nearest existing ancestor must be a writable directory.
void check_creatable_dir(const fs::path& dir, const char* flag) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec)) {
    throw InputError(std::string("--") + flag + " " + dir.string() + ": '" + p.string() +
                     "' is not a directory");
  }
  if (access(p.c_str(), W_OK) != 0) {
    throw InputError(std::string("--") + flag + " " + dir.string() + ": the directory '" +
                     p.string() + "' is not writable");
  }
}

// --power: for each cell, how large a drop the comparison flags 9 times in 10 at the cell's
// number of trials, resampling the cell's baseline.
int run_power(const Scenario& scenario, const History& history, const BaselineSpec& spec,
              double alpha, int repetitions) {
  const Baselines baselines = resolve_baselines(spec, scenario, history);
  std::cout << "cell  reference  trials  median (cm)  false alarms  drop flagged 9 in 10\n";
  for (const auto& cell : scenario.cells) {
    const auto b = baselines.cells.find(cell.name);
    if (b == baselines.cells.end() || b->second.evaluation.trials.empty()) {
      std::cout << cell.name << "  no reference: "
                << (b == baselines.cells.end() ? baselines.missing.at(cell.name)
                                               : "the baseline has no trials")
                << "\n";
      continue;
    }
    PowerOptions options;
    options.trials = cell.trials;
    options.alpha = alpha;
    options.repetitions = repetitions;
    options.step_cm = std::max(1.0, cell.course_m * 100.0 / 200.0);
    const PowerCurve curve = detection_power(stability_sample(b->second.evaluation), options);
    std::string at = "none (even falling at the start is not flagged that often)";
    if (curve.at_target) {
      at = "every fall " + formatted("%.0f", curve.at_target->drop_cm) + " cm earlier: median -" +
           formatted("%.0f", curve.at_target->median_drop_cm) + " cm";
      if (curve.at_target->median_drop_percent) {
        at += " (-" + formatted("%.1f", *curve.at_target->median_drop_percent) + "%)";
      }
      at += ", flagged " + formatted("%.3f", curve.at_target->detection_rate);
    }
    std::cout << cell.name << "  " << b->second.source << "  " << b->second.evaluation.trials.size()
              << " -> " << cell.trials << "  " << formatted("%.1f", curve.reference_median_cm)
              << "  " << formatted("%.4f", curve.false_alarm_rate) << "  " << at << "\n";
    for (const auto& p : curve.points) {
      std::cout << "    drop " << formatted("%6.0f", p.drop_cm) << " cm  median -"
                << formatted("%6.1f", p.median_drop_cm) << " cm  flagged "
                << formatted("%.3f", p.detection_rate) << "\n";
    }
  }
  return 0;
}

int run_regress_command(const Args& args) {
  const Scenario scenario = load_scenario(args.str("scenarios"));
  const double alpha = args.number("alpha");
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw InputError("--alpha must lie strictly between 0 and 1 (got " + args.str("alpha") + ")");
  }
  RegressOptions options;
  options.baseline = parse_baseline_spec(args.str("baseline"));
  options.alpha = alpha;
  options.threads = static_cast<int>(args.integer("threads", 1, 256));
  options.update_baseline = args.has("update-baseline");
  const fs::path db = args.str("db");
  int fewest_trials = std::numeric_limits<int>::max(), most_trials = 0;
  for (const auto& cell : scenario.cells) {
    fewest_trials = std::min(fewest_trials, cell.trials);
    most_trials = std::max(most_trials, cell.trials);
  }
  const ShardOptions shards = read_shard_options(args, fewest_trials);
  const std::optional<std::string> out = args.maybe("out");
  if ((shards.shard || shards.gathers()) && (!out || args.has("power"))) {
    throw InputError(
        "gaitcoach regress: --shard and --shards need --out DIR, where the shards "
        "keep their trials, and no --power");
  }
  // A shard reads no baseline and writes no history: only the run that gathers them does.
  std::optional<History> history;
  if (!shards.shard) history.emplace(History::open(db));

  if (args.has("power")) {
    return run_power(scenario, *history, options.baseline, alpha,
                     static_cast<int>(args.integer("power-repetitions", 1, 1000000)));
  }

  const std::optional<std::string> junit = args.maybe("junit");
  if (out) check_creatable_dir(*out, "out");
  if (junit) check_writable_parent(*junit, "junit");

  const RobotModel model = load_model(args);
  const std::string model_key =
      args.maybe("urdf").value_or("builtin") + "/" + args.str("collision");
  const CellSetupFunction setup = [&](const ScenarioCell& cell) {
    SimConfig config;
    config.uncertainty = load_uncertainty(cell.uncertainty);
    config.physics = parse_physics(cell.physics, "physics");
    nlohmann::ordered_json canonical = {
        {"cycle", cell.cycle.string()},
        {"policy", cell.policy},
        {"policy_dir", cell.policy_dir ? cell.policy_dir->string() : ""},
        {"uncertainty", uncertainty_json(config.uncertainty)},
        {"trials", cell.trials},
        {"course_m", cell.course_m},
        {"seed", cell.seed},
        {"model", model_key},
        {"physics_dt_s", config.physics_dt_s},
        {"control_dt_s", config.control_dt_s}};
    add_to_config(canonical, cell.options);
    // Only when not the default, so that a Bullet cell's hash stays what it was before cells
    // could name their engine.
    add_non_default_settings(canonical, config);
    return CellSetup{sim_factory(model, config), config_hash(canonical.dump())};
  };

  options.run_time = iso_now();
  options.git_commit = git_commit();
  options.label = options.run_time + "/" + std::to_string(getpid());
  // With --out every cell's trials are kept as they end in out/.resume/; --resume runs only
  // those missing there, under the killed run's label, start time and keys.
  if (args.has("resume") && !out) {
    throw InputError("gaitcoach regress: --resume needs --out DIR, where the run keeps its trials");
  }
  const auto cell_prefix = [](std::size_t cell) {
    char prefix[32];
    std::snprintf(prefix, sizeof prefix, "cell_%03zu_", cell);
    return std::string(prefix);
  };
  const auto log = [](const std::string& line) { std::cerr << "regress " << line << "\n"; };
  if (shards.shard) {
    // One shard: its range of every cell's trials, kept in out/.shards/K/.
    const std::unique_ptr<RunJournal> journal =
        open_shard_journal(args, *out, *shards.shard, options.run_time);
    if (!shard_done(*journal)) {
      ShardTrialStores cell_stores(*journal, *shards.shard, next_shard_attempt(*journal));
      options.cell_store = [&](std::size_t cell) {
        return cell_stores.add(cell_prefix(cell), scenario.cells[cell].trials);
      };
      run_regress_trials(scenario, options, setup, log);
      mark_shard_done(*journal, *shards.shard);
    }
    say_shard_done(*shards.shard, *out);
    return 0;
  }
  std::unique_ptr<RunJournal> journal;
  std::vector<std::unique_ptr<JournalTrialStore>> stores;
  if (out) {
    journal = open_journal(args, *out, options.run_time, output_neutral_flags());
    if (const auto& done = journal->finished()) {
      std::cout << *out << " holds this regress run finished already (regress run "
                << done->value("regress_run_id", std::int64_t{0}) << " in " << db.string()
                << "): nothing to resume\n";
      return done->value("exit_status", 0);
    }
    options.run_time = journal->run_time();
    options.label = options.run_time + "/" + journal->run_key().substr(0, 8);
    options.run_key = journal->run_key();
    if (shards.gathers()) {
      run_shards(args, shards, *out, *journal,
                 ShardCost{most_trials, static_cast<int>(scenario.cells.size()),
                           EvaluationSpec{}.max_time_s, options.threads});
    }
    options.cell_store = [&](std::size_t cell) {
      stores.push_back(std::make_unique<JournalTrialStore>(*journal, cell_prefix(cell)));
      return stores.back().get();
    };
  }
  const RegressReport report = run_regress(scenario, *history, options, setup, log);
  if (journal && journal->resumed()) {
    int kept = 0, trials = 0;
    for (const auto& s : stores) kept += s->kept_count();
    for (const auto& c : scenario.cells) trials += c.trials;
    std::cerr << "resumed " << *out << ": " << kept << " of " << trials
              << " trials kept by the killed run, " << trials - kept << " run now\n";
  }

  if (out) write_regress_outputs(*out, report, *history);
  if (junit) write_junit(*junit, regress_junit(report));
  if (journal) {
    journal->finish({{"history", db.string()},
                     {"regress_run_id", report.regress_run_id},
                     {"exit_status", exit_status(report)}});
    remove_shard_journals(*out);
  }
  std::cout << regress_table(report);
  return exit_status(report);
}

}  // namespace

Command regress_command() {
  Command c;
  c.name = "regress";
  c.summary = "nightly stability regression over a scenario matrix, with JUnit XML";
  c.usage =
      "--scenarios FILE [--db PATH] [--baseline latest|marked|RUN_ID|FILE] [--out DIR] "
      "[--junit FILE] [--alpha 0.01] [--update-baseline] [--threads N] [--resume]";
  c.description =
      "Runs every cell of the scenario file (YAML or JSON, docs/nightly.md) one after the other,\n"
      "each cell's trials in parallel, records each in the results history, and compares it with\n"
      "the baseline's same cell: distance before falling by Mann-Whitney U, finishing the course\n"
      "by Fisher's exact test. A cell regresses when either test is significant at alpha in the\n"
      "worse direction; a change within noise is shown as \"~\". Prints the table; with --out\n"
      "writes DIR/regress.md, DIR/regress.json (usable as --baseline FILE) and a trend figure\n"
      "per cell, with --junit a JUnit XML report. Exit status: 0 no cell regressed, 3 a cell\n"
      "regressed, 1 a cell failed to run, 2 bad input. --power runs nothing: it estimates, from\n"
      "each cell's baseline, how large a drop in distance the comparison flags 9 times in 10.\n"
      "With --out every trial is kept as it ends (DIR/.resume/): a killed run given again with\n"
      "--resume runs only the trials missing there and records each cell once.";
  c.flags = {
      {"scenarios", "FILE", "the scenario matrix (YAML or JSON)", ""},
      {"db", "PATH", "the results history", "gaitcoach.db"},
      {"baseline", "SPEC",
       "latest (each cell's previous run), marked (each cell's marked baseline), a regress "
       "run id, or a regress.json",
       "latest"},
      {"out", "DIR", "where regress.md, regress.json and the trend figures go", ""},
      {"junit", "FILE", "JUnit XML report", ""},
      {"alpha", "P", "significance level of both tests", "0.01"},
      {"update-baseline", "", "mark this run's cells as their cells' baselines", ""},
      {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
      {"power", "", "estimate the detection power from the baselines instead of running", ""},
      {"power-repetitions", "N", "resampled comparisons per drop for --power", "2000"},
      resume_flag("cells' trials (with --out)")};
  append(c.flags, shard_flags());
  append(c.flags, model_flags());
  c.run = run_regress_command;
  return c;
}

}  // namespace gaitcoach::cli
