#include "controller/study/pipeline.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "controller/advice/advice_session.hpp"
#include "controller/capture/capture.hpp"
#include "controller/capture/walk_recording.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/demonstration/demonstration_session.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/evaluation/tune.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/policy/train.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/run_layout.hpp"
#include "controller/study/trial_set_output.hpp"
#include "controller/uses.hpp"
#include "controller/walk/gait_common.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/history.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/kinematics.hpp"
#include "teacher_bot/bot_teacher.hpp"

namespace gaitcoach::controller {

void PipelineOptions::apply_quick() {
  quick = true;
  walk_trials = 3;
  walk_distance_m = 2.0;
  evaluation_trials = 3;
  course_m = 2.0;
  demonstration_minutes = 1.0;
  demonstration_sessions = 1;
  advice_rounds = 2;
  advice_trials = 2;
  tuning_trials = 2;
}

PipelineSeeds pipeline_seeds(const PipelineOptions& o) {
  const auto range = [](std::uint64_t first, int count) {
    return std::make_pair(first, first + static_cast<std::uint64_t>(std::max(count, 1)) - 1);
  };
  PipelineSeeds s;
  s.walks = range(o.seed, o.walk_trials);
  s.tuning =
      range(o.tuning_seed.value_or(o.seed + 2000), std::max(o.tuning_trials, o.advice_trials));
  s.evaluation = range(o.evaluation_seed.value_or(o.seed + 1000), o.evaluation_trials);
  s.demonstrations = o.seed + 3000;
  const auto text = [](std::pair<std::uint64_t, std::uint64_t> r) {
    return std::to_string(r.first) + "-" + std::to_string(r.second);
  };
  const auto refuse = [&](const std::string& what, std::pair<std::uint64_t, std::uint64_t> r) {
    if (seed_ranges_overlap(s.evaluation, r)) {
      throw InputError("pipeline: the evaluation seeds " + text(s.evaluation) + " overlap the " +
                       what + " seeds " + text(r) +
                       ": no choice or lesson may see the trials it is judged on (--seed, "
                       "--tuning-seed, --evaluation-seed)");
    }
  };
  refuse("tuning", s.tuning);
  refuse("walks'", s.walks);
  refuse("demonstrations' first", {s.demonstrations, s.demonstrations});
  return s;
}

namespace {

// The smoothing windows tune chooses among for a cycle of T positions: 5 control cycles (the
// `demonstrate` default), half a cycle and one cycle.
std::vector<int> candidate_windows(int T) {
  std::vector<int> w{SensorSmoother::kDefaultWindow, std::max(1, T / 2), T};
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

struct Stage {
  const PipelineOptions& options;
  const RobotFactory& factory;
  const std::function<void(const std::string&)>& log;
  History& history;
  PipelineSeeds seeds;
  nlohmann::ordered_json policies = nlohmann::ordered_json::array();
  nlohmann::ordered_json tuned = nlohmann::ordered_json::object();
  std::map<std::string, PolicyOptions> tuned_options{};  // by tune label: the choice applied

  RunLayout layout{options.out};

  // Chooses `parameters` of a policy with tune on the tuning seeds, writes
  // tuning/<label>/tune.json, and returns `base` with the choice.
  PolicyOptions tune_policy(const std::string& label, const std::string& policy,
                            const CycleDirectory& cycle, const std::string& cycle_dir,
                            const std::string& policy_dir, std::vector<TuneParameter> parameters,
                            TuneSearch search = TuneSearch::kGrid, int passes = 1,
                            const PolicyOptions& base = {}) {
    TuneSpec spec;
    spec.policy = policy;
    if (!policy_dir.empty()) spec.policy_dir = policy_dir;
    spec.base = base;
    spec.parameters = std::move(parameters);
    spec.search = search;
    spec.passes = passes;
    spec.evaluation.trials = options.tuning_trials;
    spec.evaluation.seed = seeds.tuning.first;
    spec.evaluation.course_m = options.course_m;
    spec.evaluation.threads = options.threads;
    spec.evaluation_seeds = seeds.evaluation;
    const TuneResult result = run_tune(cycle, factory, spec);
    nlohmann::ordered_json extra{{"label", label}, {"cycle", cycle_dir}, {"commit", git_commit()}};
    const auto dir = layout.tuning(label);
    std::filesystem::create_directories(dir);
    const nlohmann::ordered_json j = to_json(result, spec, extra);
    write_file_atomic(dir / "tune.json", j.dump(2) + "\n");
    tuned[label] = {{"file", "tuning/" + label + "/tune.json"}, {"choice", j["choice"]["values"]}};
    PolicyOptions chosen = base;
    std::string text;
    for (const auto& [name, v] : result.rows[result.chosen].values) {
      set_parameter(chosen, policy, name, v);
      text += " " + name + "=" + format_number(v);
    }
    tuned_options[label] = chosen;
    const DistanceSummary& s = result.rows[result.chosen].summary;
    std::ostringstream line;
    line << "tuning/" << label << ": chose" << text << " of " << result.rows.size()
         << " candidates on seeds " << seeds.tuning.first << "-"
         << seeds.tuning.first + static_cast<std::uint64_t>(options.tuning_trials) - 1
         << " (median " << s.median_cm << " cm, " << s.finished << "/" << s.trials << " finished)";
    log(line.str());
    return chosen;
  }

  // Records one engine's walks and captures its cycle, with the models of its readings' running
  // means over `windows` control cycles (none given: candidate_windows of its own T).
  CycleDirectory record_and_capture(const std::string& engine, std::vector<int> windows = {}) {
    WalkTrialSpec spec;
    spec.engine.engine = engine;
    spec.engine.speed_mps = options.speed_mps;
    spec.engine.cycle_s = factory(options.seed)->cycle_s();
    spec.distance_m = options.walk_distance_m;
    std::vector<std::uint64_t> seeds;
    for (int i = 0; i < options.walk_trials; ++i)
      seeds.push_back(options.seed + static_cast<std::uint64_t>(i));
    const auto outcomes = run_walk_trials(factory, spec, seeds, options.threads);
    const auto walk_dir = layout.walks(engine);
    nlohmann::json simulator = {{"physics", options.physics},
                                {"servo_damping", options.servo_damping},
                                {"solver_iterations", options.solver_iterations}};
    if (options.physics_dt_s) simulator["physics_dt_s"] = *options.physics_dt_s;
    const auto summary = write_walk_recording(walk_dir, spec, options.seed, outcomes, simulator);
    log("walks/" + engine + ": " + std::to_string(summary["completed"].get<int>()) + "/" +
        std::to_string(outcomes.size()) + " trials walked " + std::to_string(spec.distance_m) +
        " m");

    nlohmann::json loaded_summary;
    std::vector<std::string> skipped;
    const auto trials = load_completed_trials(walk_dir, loaded_summary, skipped);
    CaptureResult captured = capture_cycle(trials, CaptureOptions{});
    if (windows.empty()) windows = candidate_windows(captured.cycle.cycle.T());
    for (int w : windows) {
      CaptureOptions capture;
      capture.T = captured.cycle.cycle.T();
      capture.smoothing_window = w;
      const CaptureResult smoothed = capture_cycle(trials, capture);
      if (!smoothed.cycle.smoothed) continue;  // a window of 1: the model itself
      if (!captured.cycle.smoothed) {
        captured.cycle.smoothed = smoothed.cycle.smoothed;
      } else {
        captured.cycle.other_smoothed.push_back(*smoothed.cycle.smoothed);
      }
    }
    captured.cycle.info["engine"] = engine;
    captured.cycle.info["parameters"] = loaded_summary["parameters"];
    captured.cycle.info["recorded_with"] = recorded_simulator(loaded_summary);
    captured.cycle.info["trials_used"] = trials.size();
    captured.cycle.info["trials_left_out"] = skipped.size();
    save_cycle_directory(layout.cycle(engine), captured.cycle);
    log("cycles/" + engine + ": T = " + std::to_string(captured.cycle.cycle.T()) + " from " +
        std::to_string(captured.cycles_averaged) + " cycles (" + captured.method + ")");
    return captured.cycle;
  }

  // The flags of `gaitcoach evaluate` that run the same trials as the stage: the policy built
  // from the same cycle and policy folders, with the tune choice of `tuned_label` (`--tuned`).
  std::vector<std::string> evaluate_flags(const std::string& policy_name,
                                          const std::string& cycle_dir,
                                          const std::string& policy_dir,
                                          const std::string& tuned_label,
                                          const EvaluationSpec& spec) const {
    char course[64];
    std::snprintf(course, sizeof course, "%.17g", spec.course_m);
    std::vector<std::string> flags{"--cycle=" + cycle_dir, "--policy=" + policy_name};
    if (!policy_dir.empty()) flags.push_back("--policy-dir=" + policy_dir);
    if (!tuned_label.empty()) flags.push_back("--tuned=" + layout.tuning(tuned_label).string());
    flags.push_back("--trials=" + std::to_string(spec.trials));
    flags.push_back("--seed=" + std::to_string(spec.seed));
    flags.push_back(std::string("--course=") + course);
    return flags;
  }

  // Evaluates a policy built the way `gaitcoach evaluate` builds it (make_policy), so that the
  // evaluation's record (cycle, policy, policy_dir) re-creates it exactly; `tuned_label` names
  // the tune choice it applies. With options.shards the trials run elsewhere and are gathered.
  Evaluation evaluate_policy(const std::string& policy_name, const CycleDirectory& cycle,
                             const std::string& label, const std::string& engine,
                             const std::string& cycle_dir, const std::string& trained_on,
                             const std::string& policy_dir = "",
                             const std::string& tuned_label = "") {
    const PolicyOptions tuning =
        tuned_label.empty() ? PolicyOptions{} : tuned_options.at(tuned_label);
    const std::unique_ptr<WalkPolicy> built = make_policy(
        policy_name, cycle,
        policy_dir.empty() ? std::nullopt : std::optional<std::filesystem::path>(policy_dir),
        tuning);
    const WalkPolicy& policy = *built;
    EvaluationSpec spec;
    spec.course_m = options.course_m;
    spec.trials = options.evaluation_trials;
    spec.seed = seeds.evaluation.first;  // the same seeds for every policy, and no choice's
    spec.threads = options.threads;
    std::unique_ptr<RunJournal> gathered;
    std::optional<JournalTrialStore> store;
    if (options.shards) {
      EvaluationStage stage;
      stage.label = label;
      stage.out = layout.evaluation(label);
      stage.evaluate_flags = evaluate_flags(policy_name, cycle_dir, policy_dir, tuned_label, spec);
      stage.policy = policy.describe();
      stage.trials = spec.trials;
      stage.max_time_s = spec.max_time_s;
      stage.threads = spec.threads;
      gathered = options.shards->gather(stage);
      store.emplace(*gathered);
    }
    EvaluationRun run = evaluate(policy, factory, spec, {}, store ? &*store : nullptr);
    run.evaluation.engine = engine;
    run.evaluation.cycle = cycle_dir;
    run.evaluation.trained_on = trained_on;
    run.evaluation.uncertainty = options.uncertainty;
    TrialSetOutput output;
    output.dir = layout.evaluation(label);
    output.extra = {{"label", label},
                    {"policy_options", policy.describe()},
                    {"evaluation_seeds", {seeds.evaluation.first, seeds.evaluation.second}},
                    {"tuning_seeds", {seeds.tuning.first, seeds.tuning.second}}};
    if (!policy_dir.empty()) output.extra["policy_dir"] = policy_dir;
    if (options.control_dt_s) output.extra["control_dt_s"] = *options.control_dt_s;
    if (options.physics_dt_s) output.extra["physics_dt_s"] = *options.physics_dt_s;
    output.extra["physics"] = options.physics;
    output.extra["servo_damping"] = options.servo_damping;
    output.extra["solver_iterations"] = options.solver_iterations;
    output.info.run_time = options.run_time;
    output.info.config_hash = "pipeline";
    output.info.scenario = "pipeline";
    output.info.cell = label;
    if (gathered) {
      write_trial_set(run, output, history, *gathered);
      options.shards->clean(output.dir);
    } else {
      write_trial_set(run, output, history);
    }

    const DistanceSummary s = summarize(run.evaluation);
    nlohmann::ordered_json p;
    p["name"] = policy.name();
    p["label"] = label;
    p["engine"] = engine;
    p["trained_on"] =
        trained_on.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(trained_on);
    p["trials"] = s.trials;
    p["distances_cm"] = nlohmann::ordered_json::array();
    for (const auto& t : run.evaluation.trials) p["distances_cm"].push_back(t.distance_cm);
    p["median_cm"] = s.median_cm;
    p["q1_cm"] = s.q1_cm;
    p["q3_cm"] = s.q3_cm;
    p["min_cm"] = s.min_cm;
    p["max_cm"] = s.max_cm;
    p["finished"] = s.finished;
    p["evaluation"] = RunLayout::evaluation_relative(label);
    policies.push_back(p);
    std::ostringstream line;
    line << "evaluations/" << label << ": median " << s.median_cm << " cm, " << s.finished << "/"
         << s.trials << " finished";
    log(line.str());
    return run.evaluation;
  }
};

}  // namespace

nlohmann::ordered_json run_pipeline(const PipelineOptions& options, const RobotFactory& factory,
                                    const std::function<void(const std::string&)>& log) {
  if (options.out.empty()) throw InputError("pipeline: --out is required");
  const PipelineSeeds seeds = pipeline_seeds(options);  // refused before anything is written
  std::filesystem::create_directories(options.out);
  const RunLayout layout{options.out};
  History history =
      History::open(options.db.empty() ? layout.history_db() : std::filesystem::path(options.db));
  Stage stage{options, factory, log, history, seeds};

  // Phase 1: both engines' walks, both cycles with the initial sensory models of their readings
  // smoothed over each window tune may choose, open-loop playback.
  const CycleDirectory zmp = stage.record_and_capture("zmp");
  const std::vector<int> windows = candidate_windows(zmp.cycle.T());
  // The transfer's gate compares S, smoothed as the ZMP policy smooths it, with the sine walk's
  // readings smoothed the same way: captured with the sine cycle.
  const CycleDirectory sine = stage.record_and_capture("sine", windows);
  const std::string zmp_dir = layout.cycle("zmp").string();
  const std::string sine_dir = layout.cycle("sine").string();
  stage.evaluate_policy("open-loop", zmp, "zmp-open-loop", "zmp", zmp_dir, "");
  stage.evaluate_policy("open-loop", sine, "sine-open-loop", "sine", sine_dir, "");

  // Phase 2: the synthetic teacher advises the ZMP cycle.
  const NaoKinematics& kinematics = nao_kinematics();
  AdviseSpec advise_spec;
  advise_spec.trials = options.advice_trials;
  advise_spec.seed = seeds.tuning.first;  // a choice: on the tuning seeds
  advise_spec.course_m = options.course_m;
  advise_spec.threads = options.threads;
  advise_spec.teacher.max_rounds = options.advice_rounds;
  const AdviseResult advice = advise_cycle(zmp.cycle, kinematics, factory, advise_spec, log);
  std::filesystem::create_directories(layout.advice_dir());
  write_file_atomic(layout.advice(), to_json(advice, advise_spec).dump(2) + "\n");
  CycleDirectory advised;
  advised.cycle = advice.cycle;
  advised.info = zmp.info;
  advised.info["advice"] = to_json(advice.kept);
  advised.info["advised_from"] = "../zmp";
  // The gate's model is the papers' initial sensory model, phase 1's, of the readings smoothed
  // as S is; the models refitted on the advised walk (what the teacher last watched) go beside
  // it for --refitted-gate (docs/deviations.md, "The gate's model").
  advised.sensors = zmp.sensors;
  advised.smoothed = zmp.smoothed;
  advised.other_smoothed = zmp.other_smoothed;
  advised.info["sensor_model"] = "the initial sensory model: phase 1's capture (cycles/zmp)";
  try {
    advised.refitted_sensors = fit_sensor_model(advice.final.trials, advised.cycle.T());
    for (int w : windows) {
      if (w <= 1) continue;
      advised.refitted_smoothed.push_back(
          {w, fit_sensor_model(advice.final.trials, advised.cycle.T(), 2.0, w)});
    }
    advised.info["refitted_sensor_model"] =
        "fitted on the advised cycle's last watched execution (--refitted-gate)";
  } catch (const InputError& e) {
    advised.refitted_sensors.reset();
    advised.refitted_smoothed.clear();
    advised.info["refitted_sensor_model"] = std::string("none: ") + e.what();
    log(std::string("cycles/zmp-advised: no refitted sensor model: ") + e.what());
  }
  // The demonstrations record S over the longest window and the raw readings beside it; tune
  // chooses the policy's window below.
  const int smoothing_window = windows.back();
  save_cycle_directory(layout.cycle("zmp-advised"), advised);
  const std::string advised_dir = layout.cycle("zmp-advised").string();
  stage.evaluate_policy("advised", advised, "zmp-advised", "zmp", advised_dir, "");

  // Phase 3: real-time corrections on the advised cycle, selection, the learned policies.
  DemonstrateSpec demo_spec;
  demo_spec.sessions = options.demonstration_sessions;
  demo_spec.minutes = options.demonstration_minutes;
  demo_spec.seed = seeds.demonstrations;
  demo_spec.course_m = options.course_m;
  demo_spec.smoothing_window = smoothing_window;
  // The teacher corrects the walk it watched in phase 2: it knows how it looks going well.
  teacher::BotTeacherOptions teacher_options;
  const auto tilt = teacher::know_walk(teacher_options, advice.final.seen);
  if (tilt) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "demos/zmp: the teacher's lean reference, from the advised walk it watched: "
                  "roll %.4f rad, pitch %.4f rad over %.0f s",
                  tilt->roll_rad, tilt->pitch_rad, tilt->seconds);
    log(line);
  } else {
    log("demos/zmp: the advised walk never walked well when watched; the teacher takes its lean "
        "reference from each run's first seconds");
  }
  teacher::BotTeacher teacher(teacher_options, demo_spec.seed);
  const DemonstrationRecording recording =
      record_demonstrations(advised.cycle, factory, teacher, kinematics, demo_spec);
  const auto demo_dir = layout.demos("zmp");
  DemoDirectory demo =
      demo_directory(recording, teacher, demo_spec, advised.cycle.timestep_s, advised.cycle.T(),
                     relative_cycle_dir(demo_dir, layout.cycle("zmp-advised")));
  demo.info["teacher_watch"] =
      teacher_watch_info(advice.final.seen.trials.size(), advise_spec.seed, tilt);
  demo.info["teacher_watch"]["source"] = "advice/advice.json: the advised cycle's last watch";
  save_demo_directory(demo_dir, demo);
  log("demos/zmp: " + std::to_string(recording.runs.size()) + " runs, " +
      std::to_string(recording.falls()) + " falls, " +
      std::to_string(recording.demonstrations.size()) + " points");
  // The same teacher through the AAMAS paper's interface, on the same seeds: hip offsets, for
  // the sensor-joint policy.
  teacher::BotHipTeacher joint_teacher(teacher_options, demo_spec.seed);
  const HipDemonstrationRecording joint_recording =
      record_joint_demonstrations(advised.cycle, factory, joint_teacher, demo_spec);
  const auto joint_demo_dir = layout.demos("zmp-joints");
  DemoDirectory joint_demo = demo_directory(
      joint_recording, joint_teacher, demo_spec, advised.cycle.timestep_s, advised.cycle.T(),
      relative_cycle_dir(joint_demo_dir, layout.cycle("zmp-advised")));
  joint_demo.info["teacher_watch"] = demo.info["teacher_watch"];
  save_demo_directory(joint_demo_dir, joint_demo);
  log("demos/zmp-joints: " + std::to_string(joint_recording.runs.size()) + " runs, " +
      std::to_string(joint_recording.falls()) + " falls, " +
      std::to_string(joint_recording.demonstrations.size()) + " points");
  const std::pair<std::uint64_t, std::uint64_t> demo_seeds{
      seeds.demonstrations,
      seeds.demonstrations +
          std::max<std::uint64_t>(std::max(recording.runs.size(), joint_recording.runs.size()), 1) -
          1};
  if (seed_ranges_overlap(demo_seeds, seeds.evaluation)) {
    throw InputError("pipeline: the demonstrations ran on seeds " +
                     std::to_string(demo_seeds.first) + "-" + std::to_string(demo_seeds.second) +
                     ", which overlap the evaluation seeds; give --evaluation-seed below " +
                     std::to_string(seeds.demonstrations) + " or far above");
  }

  // The policy (whole-cycle selection, the papers' kind) and, for the ablation, the same
  // demonstrations selected point by point (docs/deviations.md, "Selection of good examples").
  const auto policy_dir = layout.policy("zmp");
  const auto point_policy_dir = layout.policy("zmp-point-selection");
  const JointDemoSource joints{std::move(joint_demo), joint_demo_dir};
  const auto train_both = [&](std::optional<int> window) {
    TrainSpec spec;
    spec.smoothing_window = window;
    const TrainOutcome trained = train_policy(demo, demo_dir, advised, layout.cycle("zmp-advised"),
                                              kinematics, spec, policy_dir, joints);
    spec.selection.rule = SelectionRule::kPoints;
    const TrainOutcome points = train_policy(demo, demo_dir, advised, layout.cycle("zmp-advised"),
                                             kinematics, spec, point_policy_dir, joints);
    log("policies/zmp: S over " + std::to_string(window.value_or(smoothing_window)) +
        " control cycles, kept " + std::to_string(trained.selection.cycles_kept) + " of " +
        std::to_string(trained.selection.cycles) + " cycles (" +
        std::to_string(trained.selection.kept) + " of " + std::to_string(trained.selection.total) +
        " points; point by point " + std::to_string(points.selection.kept) +
        "); the sensor-joint model on the " + std::to_string(trained.sensor_joint_points) +
        " joint demonstration points");
  };
  train_both(std::nullopt);
  const std::string learned = policy_dir.string();
  // Algorithm 1's smoothing window, chosen on the tuning seeds.
  std::vector<double> window_values(windows.begin(), windows.end());
  const PolicyOptions window_choice =
      stage.tune_policy("zmp-closed-loop-window", "closed-loop", advised, advised_dir, learned,
                        {{"smoothing_window", window_values}});
  const int chosen_window = window_choice.smoothing_window.value_or(smoothing_window);
  if (chosen_window != smoothing_window) train_both(chosen_window);
  stage.evaluate_policy("closed-loop", advised, "zmp-closed-loop", "zmp", advised_dir, "zmp",
                        learned);
  // An addition: the rate limit at the teacher's median correction speed.
  stage.evaluate_policy("closed-loop-limited", advised, "zmp-closed-loop-limited", "zmp",
                        advised_dir, "zmp", learned);
  stage.evaluate_policy("sensor-joint", advised, "zmp-sensor-joint", "zmp", advised_dir, "zmp",
                        learned);
  // The AAMAS paper corrects every `correction interval` timesteps and does not give the value:
  // tune chooses it.
  stage.tune_policy("zmp-sensor-joint-interval", "sensor-joint", advised, advised_dir, learned,
                    {{"correction_interval", {1, 2, 3, 5, 8, 10}}});
  stage.evaluate_policy("sensor-joint", advised, "zmp-sensor-joint-tuned", "zmp", advised_dir,
                        "zmp", learned, "zmp-sensor-joint-interval");
  // The AAMAS paper's hand-tuned A and B, tuned: one coordinate pass from the untuned A.
  stage.tune_policy("zmp-hand-tuned", "hand-tuned", advised, advised_dir, "",
                    {{"a_roll", {0.1, 0.0, 0.05, 0.2}},
                     {"a_pitch", {0.1, 0.0, 0.05, 0.2}},
                     {"b_roll_rad", {0.0, -0.01, 0.01}},
                     {"b_pitch_rad", {0.0, -0.01, 0.01}}},
                    TuneSearch::kCoordinate, 1);
  stage.evaluate_policy("hand-tuned", advised, "zmp-hand-tuned", "zmp", advised_dir, "", "",
                        "zmp-hand-tuned");

  // Transfer: the policy learned on the ZMP engine's cycle corrects the sine engine's cycle (at
  // the same fraction of the period, gated on the sine cycle's own sensor model, or on its model
  // of smoothed readings when S is smoothed over more than the default: make_policy).
  stage.evaluate_policy("closed-loop", sine, "sine-closed-loop", "sine", sine_dir, "zmp", learned);
  stage.evaluate_policy("closed-loop-limited", sine, "sine-closed-loop-limited", "sine", sine_dir,
                        "zmp", learned);
  // The AAMAS paper's transfer: its sensor-joint policy, learned on one walk, on the other.
  stage.evaluate_policy("sensor-joint", sine, "sine-sensor-joint", "sine", sine_dir, "zmp",
                        learned);
  stage.evaluate_policy("sensor-joint", sine, "sine-sensor-joint-tuned", "sine", sine_dir, "zmp",
                        learned, "zmp-sensor-joint-interval");

  nlohmann::ordered_json summary;
  summary["course_cm"] = 100.0 * options.course_m;
  summary["seed"] = options.seed;
  summary["quick"] = options.quick;
  summary["uncertainty"] = options.uncertainty;
  summary["physics"] = options.physics;
  if (options.physics_dt_s) summary["physics_dt_s"] = *options.physics_dt_s;
  if (options.control_dt_s) summary["control_dt_s"] = *options.control_dt_s;
  summary["servo_damping"] = options.servo_damping;
  summary["solver_iterations"] = options.solver_iterations;
  summary["walk_seeds"] = {seeds.walks.first, seeds.walks.second};
  summary["tuning_seeds"] = {seeds.tuning.first, seeds.tuning.second};
  summary["evaluation_seeds"] = {seeds.evaluation.first, seeds.evaluation.second};
  summary["demonstration_seeds"] = {demo_seeds.first, demo_seeds.second};
  summary["smoothing_window"] = chosen_window;
  summary["tuned"] = stage.tuned;
  summary["gaitcoach"] = version();
  summary["commit"] = git_commit();
  summary["policies"] = stage.policies;
  write_file_atomic(layout.summary(), summary.dump(2) + "\n");
  log("wrote " + layout.summary().string());
  return summary;
}

}  // namespace gaitcoach::controller
