#include <unistd.h>

#include <cmath>
#include <iostream>

#include "controller/capture/walk_recording.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/policy_flags.hpp"
#include "controller/cli/resume_flags.hpp"
#include "controller/cli/shards.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/evaluation/tune.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/trial_set_output.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/history.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {
namespace {

int run_evaluate(const Args& args) {
  const std::filesystem::path cycle_dir = args.str("cycle");
  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  const std::string policy_name = args.str("policy");
  std::optional<std::filesystem::path> policy_dir;
  if (const auto p = args.maybe("policy-dir")) policy_dir = *p;
  PolicyOptions tuning;
  if (args.has("gate-k")) tuning.gate_K = args.positive("gate-k");
  if (args.has("correction-rate")) {
    const double rate = args.number("correction-rate");
    if (!(rate >= 0) || !std::isfinite(rate)) {
      throw InputError("--correction-rate must be 0 or more (mm/s), got " +
                       args.str("correction-rate"));
    }
    tuning.max_correction_rate_mm_per_s = rate;
  }
  if (args.has("correction-interval")) {
    tuning.correction_interval = static_cast<int>(args.integer("correction-interval", 1, 100000));
  }
  read_policy_additions(args, policy_name, tuning);
  std::optional<TunedChoice> tuned;
  if (const auto d = args.maybe("tuned")) {
    tuned = read_tuned_choice(*d);
    if (tuned->policy != policy_name) {
      throw InputError("--tuned " + *d + ": tuned for the policy " + tuned->policy + ", not " +
                       policy_name);
    }
    for (const auto& [name, value] : tuned->values) {
      set_parameter(tuning, policy_name, name, value);
    }
  }
  const auto policy = make_policy(policy_name, cycle, policy_dir, tuning);
  if (const auto expected = args.maybe("expect-policy")) {
    const std::string built = config_hash(policy->describe().dump());
    if (built != *expected) {
      throw InputError("--expect-policy " + *expected + ": these flags build the policy " + built +
                       ", " + policy->describe().dump());
    }
  }

  EvaluationSpec spec;
  spec.trials = static_cast<int>(args.integer("trials", 1, 100000));
  spec.course_m = args.positive("course");
  spec.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 2147483647L));
  spec.threads = static_cast<int>(args.integer("threads", 1, 256));
  spec.max_time_s = args.positive("max-seconds");
  spec.record = trial_recording_from_string(args.choice("record", {"none", "path", "full"}));
  if (const auto p = args.maybe("perturb")) spec.perturbation = parse_joint_perturbation(*p);
  const std::pair<std::uint64_t, std::uint64_t> evaluation_seeds{
      spec.seed, spec.seed + static_cast<std::uint64_t>(spec.trials) - 1};
  if (tuned && seed_ranges_overlap(evaluation_seeds, tuned->tuning_seeds)) {
    throw InputError("--tuned " + tuned->file.string() + ": the evaluation seeds " +
                     std::to_string(evaluation_seeds.first) + "-" +
                     std::to_string(evaluation_seeds.second) + " overlap the tuning seeds " +
                     std::to_string(tuned->tuning_seeds.first) + "-" +
                     std::to_string(tuned->tuning_seeds.second) +
                     " the choice was made on; evaluate on other seeds (--seed)");
  }
  const std::filesystem::path out = args.str("out");
  const std::filesystem::path db = args.str("db");
  const ShardOptions shards = read_shard_options(args, spec.trials);
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  // A cycle plays back the walk of the simulator it was recorded on; played on another step or
  // servo law it is another walk (docs/performance.md, "The 2 ms step"). Said, not refused: such
  // a transfer is also an experiment. The engine and the control cycle are left out: playing one
  // engine's cycle on the other is the second opinion's own design (docs/second-opinion.md), and
  // the cycle player maps a cycle onto any control period (docs/playback.md).
  if (cycle.info.contains("recorded_with")) {
    nlohmann::json playing = simulator_settings(config);
    playing.erase("physics");
    playing.erase("control_dt_s");
    const std::string differs = simulator_mismatch(cycle.info["recorded_with"], playing);
    if (!differs.empty()) {
      std::cerr << "evaluate: warning: the cycle was recorded with other simulator settings: "
                << differs << "; its playback here is another walk than the one captured\n";
    }
  }
  const bool tty = isatty(STDERR_FILENO);
  const auto progress = [&](std::size_t d, std::size_t n) {
    if (tty)
      std::cerr << "\revaluate " << policy_name << ": " << d << "/" << n << " trials"
                << (d == n ? "\n" : "") << std::flush;
  };
  if (shards.shard) {
    // One shard: its trials kept in out/.shards/K/, no output and no history row.
    const std::unique_ptr<RunJournal> journal =
        open_shard_journal(args, out, *shards.shard, iso_now());
    if (!shard_done(*journal)) {
      JournalTrialStore kept(*journal);
      ShardTrialStore store(kept, *shards.shard, spec.trials, next_shard_attempt(*journal));
      evaluate(*policy, sim_factory(model, config), spec, progress, &store);
      mark_shard_done(*journal, *shards.shard);
    }
    const auto [first, last] = shard_range(*shards.shard, spec.trials);
    std::cout << "shard " << shards.shard->index << "/" << shards.shard->count << " of "
              << out.string() << ": trials " << first << "-" << last - 1 << " (seeds "
              << spec.seed + first << "-" << spec.seed + last - 1 << ") done\n";
    return 0;
  }
  History history = History::open(db);  // open first: a bad database fails before hours of work

  // Each trial is kept in out/.resume/ as it ends; --resume runs only the trials missing there.
  const std::unique_ptr<RunJournal> journal =
      open_journal(args, out, iso_now(), output_neutral_flags());
  if (const auto& done = journal->finished()) {
    std::cout << out.string() << " holds this evaluation finished already (run "
              << done->value("run_id", std::int64_t{0}) << " in " << db.string()
              << "): nothing to resume\n";
    return 0;
  }
  if (shards.gathers()) {
    run_shards(args, shards, out, *journal,
               ShardCost{spec.trials, 1, spec.max_time_s, spec.threads});
  }
  JournalTrialStore store(*journal);
  EvaluationRun run = evaluate(*policy, sim_factory(model, config), spec, progress, &store);
  if (journal->resumed()) {
    std::cerr << "resumed " << out.string() << ": " << store.kept_count() << " of " << spec.trials
              << " trials kept by the killed run, " << spec.trials - store.kept_count()
              << " run now\n";
  }
  run.evaluation.cycle = cycle_dir.string();
  run.evaluation.engine = cycle.info.value("engine", nlohmann::json("")).is_string()
                              ? cycle.info.value("engine", std::string())
                              : "";
  run.evaluation.uncertainty = args.declared("uncertainty") ? args.str("uncertainty") : "default";
  if (const auto t = args.maybe("trained-on")) run.evaluation.trained_on = *t;

  int timed_out = 0;
  for (const auto& t : run.trials) timed_out += t.timed_out ? 1 : 0;
  TrialSetOutput output;
  output.dir = out;
  output.extra = {
      {"gaitcoach", version()}, {"timed_out", timed_out}, {"policy_options", policy->describe()}};
  output.extra.update(simulator_settings(config));
  output.extra["evaluation_seeds"] = {evaluation_seeds.first, evaluation_seeds.second};
  if (tuned) {
    output.extra["tuning_seeds"] = {tuned->tuning_seeds.first, tuned->tuning_seeds.second};
    nlohmann::json values = nlohmann::json::object();
    for (const auto& [name, v] : tuned->values) values[name] = v;
    output.extra["tuned"] = {{"file", tuned->file.string()}, {"choice", values}};
  }
  if (spec.perturbation) {
    nlohmann::json perturbation = to_json(*spec.perturbation);
    int applied = 0;
    for (const auto& t : run.trials) applied += t.perturbed_at_s ? 1 : 0;
    perturbation["applied_trials"] = applied;  // a trial that ended before the time has none
    output.extra["perturbation"] = perturbation;
  }
  nlohmann::ordered_json cfg = {{"cycle", cycle_dir.string()},
                                {"policy", policy_name},
                                {"policy_dir", policy_dir ? policy_dir->string() : ""},
                                {"trials", spec.trials},
                                {"course_m", spec.course_m},
                                {"seed", spec.seed},
                                {"uncertainty", run.evaluation.uncertainty},
                                {"physics_dt_s", config.physics_dt_s},
                                {"control_dt_s", config.control_dt_s}};
  add_to_config(cfg, tuning);
  add_non_default_settings(cfg, config);
  // Only when given, so that the hash of an unperturbed run stays what it was before --perturb.
  if (spec.perturbation) cfg["perturb"] = to_json(*spec.perturbation);
  output.info.run_time = iso_now();
  output.info.config_hash = config_hash(cfg.dump());
  output.info.scenario = args.str("scenario");
  output.info.cell = args.maybe("cell").value_or(policy_name + "@" + cycle_dir.filename().string());
  const auto run_id = write_trial_set(run, output, history, *journal);
  remove_shard_journals(out);

  const DistanceSummary s = summarize(run.evaluation);
  std::cout << policy_name << " on " << cycle_dir.string() << ": median " << s.median_cm
            << " cm (q1 " << s.q1_cm << ", q3 " << s.q3_cm << ", min " << s.min_cm << ", max "
            << s.max_cm << "), " << s.finished << "/" << s.trials << " finished the "
            << spec.course_m << " m course; run " << run_id << " in " << db.string() << "\n";
  if (spec.perturbation) {
    std::cout << "perturbed " << joint_name(spec.perturbation->joint) << " by "
              << spec.perturbation->delta_rad << " rad at " << spec.perturbation->time_s << " s in "
              << output.extra["perturbation"]["applied_trials"].get<int>() << " of " << spec.trials
              << " trials\n";
  }
  long cycles = 0, corrected = 0;
  bool corrects = false;
  for (const auto& t : run.evaluation.trials) {
    cycles += t.control_cycles;
    if (t.corrected_cycles) corrects = true, corrected += *t.corrected_cycles;
  }
  if (corrects && cycles > 0) {
    std::cout << "corrected commands in " << corrected << " of " << cycles << " control cycles ("
              << 100.0 * static_cast<double>(corrected) / static_cast<double>(cycles) << " %)\n";
  }
  return 0;
}

}  // namespace

Command evaluate_command() {
  Command c;
  c.name = "evaluate";
  c.summary = "measure distance walked before falling over seeded trials";
  c.usage =
      "--cycle CYCLE_DIR --policy NAME [--trials 10] [--course 11.3] [--seed S] [--threads N] "
      "[--perturb JOINT:DELTA_RAD@TIME_S] [--resume] [--shards N [--executor local|slurm]] --out "
      "DIR";
  c.description =
      "Each trial plays the cycle with the policy until the robot falls or its torso has covered\n"
      "the course. Writes DIR/evaluation.json, DIR/trials.csv and DIR/trials/trial_NNN.csv, and\n"
      "appends the run to the results history (an SQLite database). Each trial is kept in\n"
      "DIR/.resume/ as it ends: a killed run given again with --resume runs only the trials\n"
      "missing there and writes the same files and history row as an uninterrupted run.\n"
      "With --shards N the trials are cut into N ranges of seeds, run one by one (--executor\n"
      "local) or as a Slurm job array (--executor slurm), and gathered into the same files.";
  c.flags = {
      {"cycle", "CYCLE_DIR", "a cycle directory made by `gaitcoach capture`", ""},
      {"policy", "NAME",
       "open-loop, advised, closed-loop (the RoboCup paper's Algorithm 1, every addition off), "
       "sensor-joint, hand-tuned (the AAMAS paper's C = AX + B on the hips), "
       "closed-loop-limited (closed-loop with the rate limit at the teacher's median speed, "
       "policy.json's median_correction_speed_mm_per_s) or closed-loop-linear (closed-loop "
       "with --local-model linear)",
       "open-loop"},
      {"policy-dir", "DIR", "the learned policy (the closed-loop policies, sensor-joint)", ""},
      {"trials", "N", "number of seeded trials", "10"},
      {"course", "M", "course length in metres", "11.3"},
      {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
      {"max-seconds", "S", "simulated time limit of a trial", "600"},
      {"record", "MODE",
       "per-trial recording: path (the torso every 5th control cycle), full (every cycle: "
       "commands, joints, sensors, and what the policy corrected: docs/recordings.md) or "
       "none",
       "path"},
      {"gate-k", "K", "closed-loop policies: correct only when a sensor leaves mu(t) +- K sigma(t)",
       "3"},
      {"correction-rate", "MM_PER_S",
       "closed-loop policies: the applied correction changes at most this fast per foot "
       "axis (0: as Algorithm 1, all at once; closed-loop-limited: the teacher's median speed)",
       ""},
      {"correction-interval", "N",
       "sensor-joint: correct the joints every N timesteps of the cycle, none between (the AAMAS "
       "paper's correction interval)",
       "1"},
      {"tuned", "DIR",
       "apply the choice of DIR/tune.json (gaitcoach tune of the same policy); refused when the "
       "evaluation seeds overlap its tuning seeds",
       ""},
      {"perturb", "JOINT:DELTA_RAD@TIME_S",
       "add DELTA_RAD to the command of JOINT (a Nao joint name, e.g. LHipPitch) on the first "
       "control cycle at or after TIME_S, in that cycle only, in every trial: how far a small "
       "disturbance carries (e.g. LHipPitch:1e-9@1.0)",
       ""},
      {"trained-on", "ENGINE", "the engine the policy was learned on (for the record)", ""},
      {"expect-policy", "HASH",
       "refuse to run unless the policy these flags build has this hash (of its description in "
       "evaluation.json's policy_options): what a pipeline's evaluation shard is given",
       ""},
      {"db", "PATH", "the results history", "gaitcoach.db"},
      {"scenario", "NAME", "label of the run in the history", "adhoc"},
      {"cell", "NAME", "cell name in the history (default: POLICY@CYCLE)", ""},
      {"out", "DIR", "output directory", ""},
      resume_flag("trials")};
  append(c.flags, shard_flags());
  append(c.flags, policy_addition_flags());
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_evaluate;
  return c;
}

}  // namespace gaitcoach::cli
