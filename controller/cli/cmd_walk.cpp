#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "controller/capture/walk_recording.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

int run_walk(const Args& args) {
  WalkTrialSpec spec;
  spec.engine.engine = args.choice("engine", {"zmp", "sine"});
  spec.engine.speed_mps = args.positive("speed");
  spec.engine.overrides = nlohmann::json::object();
  for (const auto& [name, value] : args.named_numbers("param")) spec.engine.overrides[name] = value;
  spec.distance_m = args.positive("distance");
  spec.max_time_s = args.positive("max-seconds");
  const long trials = args.integer("trials", 1, 10000);
  const auto seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  const int threads = static_cast<int>(args.integer("threads", 1, 256));
  const std::filesystem::path out_dir = args.str("out");
  const RobotModel model = load_model(args);
  SimConfig config = sim_config(args);
  spec.engine.cycle_s = config.control_dt_s;
  make_walk_engine(spec.engine);  // refuse bad parameters before simulating anything

  const RobotFactory factory = sim_factory(model, config);
  std::vector<std::uint64_t> seeds;
  for (long i = 0; i < trials; ++i) seeds.push_back(seed + static_cast<std::uint64_t>(i));
  const ShardOptions shards = read_shard_options(args, static_cast<int>(trials));
  const bool tty = isatty(STDERR_FILENO);
  const auto progress = [&](std::size_t d, std::size_t n) {
    if (tty)
      std::cerr << "\rwalk: " << d << "/" << n << " trials" << (d == n ? "\n" : "") << std::flush;
  };
  if (shards.shard) {
    // One shard: its trials' CSVs in out/, their results in out/.shards/K/; no summary.json.
    const std::unique_ptr<RunJournal> journal =
        open_shard_journal(args, out_dir, *shards.shard, iso_now());
    if (!shard_done(*journal)) {
      JournalWalkStore kept(*journal, out_dir);
      ShardWalkTrialStore store(kept, *shards.shard, static_cast<int>(trials),
                                next_shard_attempt(*journal));
      run_walk_trials(factory, spec, seeds, threads, progress, &store);
      mark_shard_done(*journal, *shards.shard);
    }
    say_shard_done(*shards.shard, out_dir);
    return 0;
  }
  // Each trial is kept as it ends; --resume runs only the trials missing in out/.resume/.
  const std::unique_ptr<RunJournal> journal =
      open_journal(args, out_dir, iso_now(), output_neutral_flags());
  if (journal->finished()) {
    std::cout << out_dir.string() << " holds this recording finished already: nothing to resume\n";
    return 0;
  }
  if (shards.gathers()) {
    run_shards(args, shards, out_dir, *journal,
               ShardCost{static_cast<int>(trials), 1, spec.max_time_s, threads});
  }
  JournalWalkStore store(*journal, out_dir);
  const auto outcomes = run_walk_trials(factory, spec, seeds, threads, progress, &store);
  if (journal->resumed()) {
    std::cerr << "resumed " << out_dir.string() << ": " << store.kept_count() << " of " << trials
              << " trials kept by the killed run, " << trials - store.kept_count() << " run now\n";
  }

  const nlohmann::json extra = simulator_settings(config);
  const auto summary = write_walk_recording(out_dir, spec, seed, outcomes, extra, *journal);
  remove_shard_journals(out_dir);
  int completed = 0;
  for (const auto& t : summary["trials"]) {
    const bool done = t["completed"].get<bool>();
    completed += done ? 1 : 0;
    std::cout << t["file"].get<std::string>() << "  seed " << t["seed"] << "  "
              << (t["fell"].get<bool>() ? "FELL" : (done ? "done" : "stopped")) << " after "
              << t["distance_m"].get<double>() << " m in " << t["duration_s"].get<double>()
              << " s, speed " << t["mean_speed_mps"].get<double>() << " m/s, slip median "
              << t["median_foot_slip_mm"].get<double>() << " mm\n";
  }
  std::cout << completed << "/" << outcomes.size() << " trials walked " << spec.distance_m
            << " m without falling; wrote " << (out_dir / "summary.json").string() << "\n";
  return 0;
}

}  // namespace

Command walk_command() {
  Command c;
  c.name = "walk";
  c.summary = "record seeded trials of a walk engine on the simulated Nao";
  c.usage = "--engine zmp|sine --speed V --distance D --trials N --seed S [--resume] --out DIR";
  c.description =
      "Each trial starts from standing, walks straight forward until the torso has covered the\n"
      "distance, then stops and stands. Writes DIR/trial_NNN.csv (one row per control cycle:\n"
      "commands, measured joints, sensors, ground truth, the engine's phase; docs/recordings.md)\n"
      "and DIR/summary.json. Each trial is kept as it ends (DIR/.resume/): a killed run given\n"
      "again with --resume runs only the trials missing there.";
  c.flags = {
      {"engine", "NAME", "zmp (preview control, the papers' W2) or sine (open loop, W1)", "zmp"},
      {"speed", "V", "forward speed in m/s", "0.1"},
      {"distance", "D", "metres to walk in each trial", "3"},
      {"trials", "N", "number of seeded trials", "10"},
      {"threads", "N", "trials run in parallel on this many threads",
       std::to_string(default_threads())},
      {"max-seconds", "S", "simulated time limit per trial", "120"},
      {"param", "NAME=VALUE", "override an engine parameter", "", true},
      {"out", "DIR", "output directory", ""},
      resume_flag("trials")};
  append(c.flags, shard_flags());
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_walk;
  return c;
}

}  // namespace gaitcoach::cli
