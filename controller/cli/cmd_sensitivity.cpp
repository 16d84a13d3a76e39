#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "controller/capture/walk_recording.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uncertainty_spec.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/evaluation/sensitivity.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/trial_set_output.hpp"
#include "controller/walk/walk_engine.hpp"
#include "reports/history.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/io/staging_dir.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {
namespace {

namespace fs = std::filesystem;

// The largest scale the uncertainty validator takes for a source (sim/uncertainty.cpp).
constexpr double kMaxScale = 10.0;

// The simulator settings that differ from the defaults, for the figure's subtitle: a curve made
// at another step or servo law must say so where it is looked at.
std::string sim_settings_suffix(const SimConfig& config) {
  const SimConfig defaults;
  std::string s;
  if (config.physics_dt_s != defaults.physics_dt_s) {
    char step[48];
    std::snprintf(step, sizeof step, ", %g ms steps", 1000.0 * config.physics_dt_s);
    s += step;
  }
  if (config.servo.damping != defaults.servo.damping) {
    s += std::string(", ") + servo_damping_name(config.servo.damping) + " servo damping";
  }
  if (config.solver_iterations != defaults.solver_iterations) {
    s += ", " + std::to_string(config.solver_iterations) + " solver iterations";
  }
  return s;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

std::optional<WalkTrialSpec> engine_spec(const Args& args, const SimConfig& config) {
  if (!args.has("engine")) {
    for (const char* flag : {"speed", "param", "engine-distance"}) {
      if (args.has(flag)) {
        throw InputError(std::string("gaitcoach sensitivity: --") + flag +
                         " configures the walk engine's check and needs --engine zmp|sine");
      }
    }
    return std::nullopt;
  }
  WalkTrialSpec spec;
  spec.engine.engine = args.choice("engine", {"zmp", "sine"});
  spec.engine.speed_mps = args.positive("speed");
  spec.engine.overrides = nlohmann::json::object();
  for (const auto& [name, value] : args.named_numbers("param")) spec.engine.overrides[name] = value;
  spec.engine.cycle_s = config.control_dt_s;
  spec.distance_m = args.positive("engine-distance");
  spec.record = false;
  make_walk_engine(spec.engine);  // refuse bad parameters before simulating anything
  return spec;
}

int run_sensitivity_command(const Args& args) {
  // The sweep's own flags first: a bad list is refused before anything is read or written.
  SensitivitySpec spec;
  spec.sources = parse_source_list(args.str("sources"), uncertainty_source_names());
  spec.scales = parse_scale_list(args.str("scales"), kMaxScale);
  if (args.has("no-noise") &&
      std::find(spec.sources.begin(), spec.sources.end(), "sensor_noise") != spec.sources.end()) {
    throw InputError(
        "gaitcoach sensitivity: --no-noise switches off the sensor noise that "
        "--sources sensor_noise would vary; leave sensor_noise out or drop --no-noise");
  }
  const std::string base = args.choice("base", {"none", "default"});
  if (base == "none" && args.has("uncertainty")) {
    throw InputError(
        "gaitcoach sensitivity: --base none starts from a perfect world and would "
        "ignore --uncertainty " +
        args.str("uncertainty") + "; give one of them");
  }
  spec.trials = static_cast<int>(args.integer("trials", 1, 100000));
  spec.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  spec.threads = static_cast<int>(args.integer("threads", 1, 256));
  spec.course_m = args.positive("course");
  spec.max_time_s = args.positive("max-seconds");
  const fs::path out = args.str("out");
  const fs::path db = args.str("db");
  const fs::path cycle_dir = args.str("cycle");

  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  const auto playback = make_policy("open-loop", cycle, std::nullopt);
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  spec.engine = engine_spec(args, config);
  const std::string base_spec = base == "none" ? "none" : args.str("uncertainty");
  const UncertaintyConfig base_config =
      base == "none" ? UncertaintyConfig::none() : config.uncertainty;

  // Every cell's world, checked before the first trial: a scale can be in range and still
  // give a magnitude the model refuses (friction_patches at 10 could lose all friction).
  std::vector<SimConfig> worlds;
  for (const auto& source : spec.sources) {
    for (double scale : spec.scales) {
      SimConfig world = config;
      world.uncertainty = with_source_scaled(base_config, source, scale);
      validate_uncertainty(world.uncertainty,
                           "--scales " + format_number(scale) + " for " + source);
      worlds.push_back(world);
    }
  }
  const ShardOptions shards = read_shard_options(args, spec.trials);
  // A shard writes no history; the run that gathers the shards opens it first, so a bad
  // database fails before the trials.
  std::optional<History> history;
  if (!shards.shard) history.emplace(History::open(db));
  // Every trial is kept as it ends in out/.resume/ (a shard's in out/.shards/K/); --resume runs
  // only those missing there.
  const std::unique_ptr<RunJournal> journal =
      shards.shard ? open_shard_journal(args, out, *shards.shard, iso_now())
                   : open_journal(args, out, iso_now(), output_neutral_flags());
  if (journal->finished() || (shards.shard && shard_done(*journal))) {
    std::cout << out.string() << " holds this " << (shards.shard ? "shard" : "sweep")
              << " finished already: nothing to resume\n";
    return 0;
  }
  if (shards.gathers()) {
    const int cells = static_cast<int>(worlds.size()) * (spec.engine ? 2 : 1);
    run_shards(args, shards, out, *journal,
               ShardCost{spec.trials, cells,
                         spec.engine ? std::max(spec.max_time_s, spec.engine->max_time_s)
                                     : spec.max_time_s,
                         spec.threads});
  }
  const int attempt = shards.shard ? next_shard_attempt(*journal) : 0;
  std::vector<std::unique_ptr<JournalTrialStore>> playback_stores;
  std::vector<std::unique_ptr<JournalWalkStore>> engine_stores;
  std::vector<std::unique_ptr<TrialStore>> playback_windows;
  std::vector<std::unique_ptr<WalkTrialStore>> engine_windows;
  const auto cell_prefix = [](std::size_t cell) {
    char prefix[32];
    std::snprintf(prefix, sizeof prefix, "cell_%03zu_", cell);
    return std::string(prefix);
  };
  spec.playback_store = [&](std::size_t cell) -> TrialStore* {
    playback_stores.push_back(std::make_unique<JournalTrialStore>(*journal, cell_prefix(cell)));
    if (!shards.shard) return playback_stores.back().get();
    playback_windows.push_back(std::make_unique<ShardTrialStore>(
        *playback_stores.back(), *shards.shard, spec.trials, attempt));
    return playback_windows.back().get();
  };
  spec.engine_store = [&](std::size_t cell) -> WalkTrialStore* {
    engine_stores.push_back(
        std::make_unique<JournalWalkStore>(*journal, out, cell_prefix(cell) + "engine_"));
    if (!shards.shard) return engine_stores.back().get();
    engine_windows.push_back(std::make_unique<ShardWalkTrialStore>(
        *engine_stores.back(), *shards.shard, spec.trials, attempt));
    return engine_windows.back().get();
  };

  const std::string model_key =
      args.maybe("urdf").value_or("builtin") + "/" + args.str("collision");
  const SensitivitySetupFunction setup = [&](const SensitivityCell& cell) {
    const auto source = std::find(spec.sources.begin(), spec.sources.end(), cell.source);
    const auto scale = std::find(spec.scales.begin(), spec.scales.end(), cell.scale);
    const SimConfig& world =
        worlds.at(static_cast<std::size_t>(source - spec.sources.begin()) * spec.scales.size() +
                  static_cast<std::size_t>(scale - spec.scales.begin()));
    return SensitivityCellSetup{sim_factory(model, world),
                                nlohmann::ordered_json::parse(uncertainty_json(world.uncertainty)),
                                base_spec + "+" + cell.source + "@" + format_number(cell.scale)};
  };
  const bool tty = isatty(STDERR_FILENO);
  SensitivityResult result =
      run_sensitivity(*playback, setup, spec, [&](std::size_t d, std::size_t n) {
        if (tty)
          std::cerr << "\rsensitivity: " << d << "/" << n << " trials" << (d == n ? "\n" : "")
                    << std::flush;
      });
  if (shards.shard) {
    mark_shard_done(*journal, *shards.shard);
    say_shard_done(*shards.shard, out);
    return 0;
  }
  StagingDir staging(out);  // removed unless every file is written
  const std::string cycle_engine = cycle.info.contains("engine") && cycle.info["engine"].is_string()
                                       ? cycle.info["engine"].get<std::string>()
                                       : "";
  for (auto& cell : result.cells) {
    cell.evaluation.cycle = cycle_dir.string();
    cell.evaluation.engine = cycle_engine;
  }

  nlohmann::ordered_json configuration = {
      {"gaitcoach", version()},        {"commit", git_commit()},     {"cycle", cycle_dir.string()},
      {"cycle_engine", cycle_engine},  {"policy", playback->name()}, {"base", base},
      {"base_uncertainty", base_spec}, {"sources", spec.sources},    {"scales", spec.scales},
      {"trials", spec.trials},         {"seed", spec.seed}};
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < spec.trials; ++i) seeds.push_back(spec.seed + static_cast<std::uint64_t>(i));
  configuration["seeds"] = seeds;
  configuration["course_m"] = spec.course_m;
  configuration["max_time_s"] = spec.max_time_s;
  if (spec.engine) {
    configuration["engine"] = spec.engine->engine.engine;
    configuration["engine_speed_mps"] = spec.engine->engine.speed_mps;
    configuration["engine_parameters"] = spec.engine->engine.overrides;
    configuration["engine_distance_m"] = spec.engine->distance_m;
    configuration["engine_max_time_s"] = spec.engine->max_time_s;
  } else {
    configuration["engine"] = nullptr;
  }
  configuration["model"] = model_key;
  configuration["sensor_noise_switched_on"] = config.noise.enabled;
  const nlohmann::json settings = simulator_settings(config);
  for (const auto& [key, value] : settings.items()) configuration[key] = value;

  const std::string subtitle = playback->name() + " playback of " + cycle_dir.filename().string() +
                               ", " + std::to_string(spec.trials) + " trials per point, base " +
                               base_spec + ", " + physics_name(config.physics) +
                               sim_settings_suffix(config);
  // Everything encoded before anything is written.
  const std::string csv = sensitivity_csv(result);
  const std::string json = sensitivity_json(result, configuration).dump(2) + "\n";
  const std::string png = sensitivity_png(result, subtitle);
  write_file_atomic(staging.path() / "sensitivity.csv", csv);
  write_file_atomic(staging.path() / "sensitivity.json", json);
  write_file_atomic(staging.path() / "sensitivity.png", png);
  if (journal->resumed()) {
    int kept = 0;
    for (const auto& s : playback_stores) kept += s->kept_count();
    for (const auto& s : engine_stores) kept += s->kept_count();
    const std::size_t total =
        result.cells.size() * static_cast<std::size_t>(spec.trials) * (spec.engine ? 2u : 1u);
    std::cerr << "resumed " << out.string() << ": " << kept << " of " << total
              << " trials kept by the killed run, " << total - static_cast<std::size_t>(kept)
              << " run now\n";
  }

  // The rows before the folder is moved into place: a run killed between the two, resumed,
  // finds its rows by their keys and records nothing twice.
  RunInfo info;
  info.run_time = journal->run_time();
  info.git_commit = git_commit();
  info.scenario = args.str("scenario");
  std::vector<std::int64_t> run_ids;
  for (const auto& cell : result.cells) {
    nlohmann::ordered_json canonical = {{"cycle", cycle_dir.string()},
                                        {"policy", playback->name()},
                                        {"policy_dir", ""},
                                        {"uncertainty", cell.uncertainty.dump(2)},
                                        {"trials", spec.trials},
                                        {"course_m", spec.course_m},
                                        {"seed", spec.seed},
                                        {"model", model_key},
                                        {"physics_dt_s", config.physics_dt_s},
                                        {"control_dt_s", config.control_dt_s}};
    add_non_default_settings(canonical, config);
    info.config_hash = config_hash(canonical.dump());
    info.cell =
        "sensitivity:" + cell.label + "/" + playback->name() + "@" + cycle_dir.filename().string();
    info.run_key = journal->run_key() + "/" + std::to_string(run_ids.size());
    run_ids.push_back(history->record(cell.evaluation, info));
  }
  journal->finish_staged(staging.path(), {{"history", db.string()}, {"run_ids", run_ids}});
  staging.commit();

  std::cout << sensitivity_table(result);
  std::cout << "wrote " << (staging.final_path() / "sensitivity.csv").string()
            << ", sensitivity.json and sensitivity.png; history runs " << run_ids.front() << " to "
            << run_ids.back() << " in " << db.string() << "\n";
  return 0;
}

}  // namespace

Command sensitivity_command() {
  Command c;
  c.name = "sensitivity";
  c.summary = "distance walked against the scale of each uncertainty source alone";
  c.usage =
      "--cycle CYCLE_DIR [--engine zmp|sine] [--sources servo,floor,...] "
      "[--scales 0,0.25,0.5,1,2,4] [--base none|default] [--trials N] [--seed S] [--threads T] "
      "[--resume] --out DIR";
  c.description =
      "For each source of the uncertainty model and each scale: starts from the base world\n"
      "(--base), switches that source on at that scale (0: the source has no effect) and leaves\n"
      "the others as the base has them; then plays the cycle back open loop on the seeded trials\n"
      "S..S+N-1, as `gaitcoach evaluate --policy open-loop` would in that world. With --engine,\n"
      "also walks the engine itself --engine-distance metres on the same seeds in the same world.\n"
      "Every trial of every cell runs in one pool of --threads threads; the results are the same\n"
      "at any thread count. Writes DIR/sensitivity.csv (per source and scale: trials, median_cm,\n"
      "q25_cm, q75_cm, finished, engine_completed), DIR/sensitivity.json (the same, each cell's\n"
      "uncertainty parameters and trials, and the run's configuration) and DIR/sensitivity.png,\n"
      "all at once or none; prints the table; records each cell in the results history as an\n"
      "evaluation (scenario --scenario, cell sensitivity:BASE+SOURCE@SCALE/open-loop@CYCLE).\n"
      "Every trial is kept as it ends (DIR/.resume/): a killed sweep given again with --resume\n"
      "runs only the trials missing there and records each cell once.";
  c.flags = {
      {"cycle", "CYCLE_DIR", "a cycle directory made by `gaitcoach capture`", ""},
      {"sources", "LIST",
       "comma-separated uncertainty sources to vary, one at a time, as the uncertainty JSON "
       "names them",
       joined(uncertainty_source_names())},
      {"scales", "LIST",
       "comma-separated scales (0 to 10) each source is set to: its parameters' magnitudes "
       "times the scale",
       "0,0.25,0.5,1,2,4"},
      {"base", "WORLD",
       "none: every other source off (a perfect world); default: the others as --uncertainty "
       "gives them",
       "default"},
      {"trials", "N", "seeded trials per source and scale", "10"},
      {"course", "M", "course length in metres: a trial that covers it has finished", "11.3"},
      {"max-seconds", "S", "simulated time limit of a playback trial", "600"},
      {"engine", "NAME",
       "also the walk engine's own check, zmp or sine: does it complete --engine-distance "
       "(walk there and stand) on the same seeds in the same world",
       ""},
      {"engine-distance", "M", "with --engine: metres the engine walks in each trial", "3"},
      {"speed", "V", "with --engine: the engine's forward speed in m/s, as `gaitcoach walk`'s",
       "0.1"},
      {"param", "NAME=VALUE", "with --engine: override an engine parameter", "", true},
      {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
      {"db", "PATH", "the results history", "gaitcoach.db"},
      {"scenario", "NAME", "label of the runs in the history", "sensitivity"},
      {"out", "DIR", "output directory", ""},
      resume_flag("trials")};
  append(c.flags, shard_flags());
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_sensitivity_command;
  return c;
}

}  // namespace gaitcoach::cli
