#include "controller/study/pipeline.hpp"

#include <cstdio>
#include <sstream>

#include "controller/advice/advice_session.hpp"
#include "controller/capture/capture.hpp"
#include "controller/capture/walk_recording.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/demonstration/demonstration_session.hpp"
#include "controller/evaluation/evaluation.hpp"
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
}

namespace {

struct Stage {
  const PipelineOptions& options;
  const RobotFactory& factory;
  const std::function<void(const std::string&)>& log;
  History& history;
  nlohmann::ordered_json policies = nlohmann::ordered_json::array();

  RunLayout layout{options.out};

  // Records one engine's walks and captures its cycle (with the model of its readings' running
  // mean over `smoothing_window` control cycles, when that is above 1).
  CycleDirectory record_and_capture(const std::string& engine, int smoothing_window = 0) {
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
    const auto summary = write_walk_recording(walk_dir, spec, options.seed, outcomes);
    log("walks/" + engine + ": " + std::to_string(summary["completed"].get<int>()) + "/" +
        std::to_string(outcomes.size()) + " trials walked " + std::to_string(spec.distance_m) +
        " m");

    nlohmann::json loaded_summary;
    std::vector<std::string> skipped;
    const auto trials = load_completed_trials(walk_dir, loaded_summary, skipped);
    CaptureOptions capture;
    capture.smoothing_window = smoothing_window;
    CaptureResult captured = capture_cycle(trials, capture);
    captured.cycle.info["engine"] = engine;
    captured.cycle.info["parameters"] = loaded_summary["parameters"];
    captured.cycle.info["trials_used"] = trials.size();
    captured.cycle.info["trials_left_out"] = skipped.size();
    save_cycle_directory(layout.cycle(engine), captured.cycle);
    log("cycles/" + engine + ": T = " + std::to_string(captured.cycle.cycle.T()) + " from " +
        std::to_string(captured.cycles_averaged) + " cycles (" + captured.method + ")");
    return captured.cycle;
  }

  // Evaluates a policy built the way `gaitcoach evaluate` builds it (make_policy), so that the
  // evaluation's record (cycle, policy, policy_dir) re-creates it exactly.
  Evaluation evaluate_policy(const std::string& policy_name, const CycleDirectory& cycle,
                             const std::string& label, const std::string& engine,
                             const std::string& cycle_dir, const std::string& trained_on,
                             const std::string& policy_dir = "", const PolicyOptions& tuning = {}) {
    const std::unique_ptr<WalkPolicy> built = make_policy(
        policy_name, cycle,
        policy_dir.empty() ? std::nullopt : std::optional<std::filesystem::path>(policy_dir),
        tuning);
    const WalkPolicy& policy = *built;
    EvaluationSpec spec;
    spec.course_m = options.course_m;
    spec.trials = options.evaluation_trials;
    spec.seed = options.seed + 1000;  // the same seeds for every policy, apart from the walks'
    spec.threads = options.threads;
    EvaluationRun run = evaluate(policy, factory, spec);
    run.evaluation.engine = engine;
    run.evaluation.cycle = cycle_dir;
    run.evaluation.trained_on = trained_on;
    run.evaluation.uncertainty = options.uncertainty;
    TrialSetOutput output;
    output.dir = layout.evaluation(label);
    output.extra = {{"label", label}, {"policy_options", policy.describe()}};
    if (!policy_dir.empty()) output.extra["policy_dir"] = policy_dir;
    if (options.control_dt_s) output.extra["control_dt_s"] = *options.control_dt_s;
    if (options.physics_dt_s) output.extra["physics_dt_s"] = *options.physics_dt_s;
    output.info.run_time = options.run_time;
    output.info.config_hash = "pipeline";
    output.info.scenario = "pipeline";
    output.info.cell = label;
    write_trial_set(run, output, history);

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
  std::filesystem::create_directories(options.out);
  const RunLayout layout{options.out};
  History history =
      History::open(options.db.empty() ? layout.history_db() : std::filesystem::path(options.db));
  Stage stage{options, factory, log, history};

  // Phase 1: both engines' walks, both cycles, open-loop playback.
  const CycleDirectory zmp = stage.record_and_capture("zmp");
  // The transfer's gate compares S, smoothed over one ZMP walk cycle (below), with the sine
  // walk's readings smoothed the same way: captured with the sine cycle.
  const CycleDirectory sine = stage.record_and_capture("sine", zmp.cycle.T());
  const std::string zmp_dir = layout.cycle("zmp").string();
  const std::string sine_dir = layout.cycle("sine").string();
  stage.evaluate_policy("open-loop", zmp, "zmp-open-loop", "zmp", zmp_dir, "");
  stage.evaluate_policy("open-loop", sine, "sine-open-loop", "sine", sine_dir, "");

  // Phase 2: the synthetic teacher advises the ZMP cycle.
  const NaoKinematics& kinematics = nao_kinematics();
  AdviseSpec advise_spec;
  advise_spec.trials = options.advice_trials;
  advise_spec.seed = options.seed + 2000;  // not the evaluation's seeds: no teaching to the test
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
  advised.sensors = zmp.sensors;
  advised.info["sensor_model"] = "the source cycle's (no advice kept)";
  if (!advice.kept.empty()) {
    // The advised walk differs from the one the sensor model was fitted on: fit mu, sigma again
    // on what the teacher saw of the advised cycle.
    try {
      advised.sensors = fit_sensor_model(advice.final.trials, advised.cycle.T());
      advised.info["sensor_model"] = "fitted on the advised cycle's last watched execution";
    } catch (const InputError& e) {
      advised.info["sensor_model"] = std::string("the source cycle's: ") + e.what();
      log(std::string("cycles/zmp-advised: kept the source sensor model: ") + e.what());
    }
  }
  // Algorithm 1's S: the accelerometer's running mean over one walk cycle. The teacher answers
  // the lean of the last second or so, which a shorter mean buries under each step's
  // accelerations (docs/teacher.md); the gate compares S with the same smoothing of the stable
  // walk's readings, fitted on what the teacher last watched.
  int smoothing_window = SensorSmoother::kDefaultWindow;
  try {
    const int window = advised.cycle.T();
    advised.smoothed = SmoothedSensorModel{
        window, fit_sensor_model(advice.final.trials, advised.cycle.T(), 2.0, window)};
    smoothing_window = window;
  } catch (const InputError& e) {
    log(std::string("cycles/zmp-advised: no model of smoothed readings, S smoothed over ") +
        std::to_string(smoothing_window) + " control cycles: " + e.what());
  }
  save_cycle_directory(layout.cycle("zmp-advised"), advised);
  const std::string advised_dir = layout.cycle("zmp-advised").string();
  stage.evaluate_policy("advised", advised, "zmp-advised", "zmp", advised_dir, "");

  // Phase 3: real-time corrections on the advised cycle, selection, the learned policies.
  DemonstrateSpec demo_spec;
  demo_spec.sessions = options.demonstration_sessions;
  demo_spec.minutes = options.demonstration_minutes;
  demo_spec.seed = options.seed + 3000;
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

  const auto policy_dir = layout.policy("zmp");
  const TrainOutcome trained =
      train_policy(demo, demo_dir, advised, layout.cycle("zmp-advised"), kinematics, TrainSpec{},
                   policy_dir, JointDemoSource{std::move(joint_demo), joint_demo_dir});
  log("policies/zmp: kept " + std::to_string(trained.selection.kept) + " of " +
      std::to_string(trained.selection.total) +
      " demonstration points; the sensor-joint model on the " +
      std::to_string(trained.sensor_joint_points) + " joint demonstration points");
  const std::string learned = policy_dir.string();
  stage.evaluate_policy("closed-loop", advised, "zmp-closed-loop", "zmp", advised_dir, "zmp",
                        learned);
  // Not in the papers: the same policy with its correction changing no faster than the
  // teacher's corrections typically moved while demonstrating.
  stage.evaluate_policy("closed-loop-limited", advised, "zmp-closed-loop-limited", "zmp",
                        advised_dir, "zmp", learned);
  stage.evaluate_policy("sensor-joint", advised, "zmp-sensor-joint", "zmp", advised_dir, "zmp",
                        learned);
  // The AAMAS paper corrects every `correction interval` timesteps and does not give the value.
  // 5 was chosen on the default run's evaluation seeds (1001-1010) and checked on 110 others
  // (docs/teacher.md).
  PolicyOptions every_fifth;
  every_fifth.correction_interval = 5;
  stage.evaluate_policy("sensor-joint", advised, "zmp-sensor-joint-interval-5", "zmp", advised_dir,
                        "zmp", learned, every_fifth);
  stage.evaluate_policy("hand-tuned", advised, "zmp-hand-tuned", "zmp", advised_dir, "");

  // Transfer: the policy learned on the ZMP engine's cycle corrects the sine engine's cycle (at
  // the same fraction of the period, gated on the sine cycle's own sensor model, or on its model
  // of smoothed readings when S is smoothed over more than the default: make_policy).
  stage.evaluate_policy("closed-loop", sine, "sine-closed-loop", "sine", sine_dir, "zmp", learned);
  stage.evaluate_policy("closed-loop-limited", sine, "sine-closed-loop-limited", "sine", sine_dir,
                        "zmp", learned);
  // The AAMAS paper's transfer: its sensor-joint policy, learned on one walk, on the other.
  stage.evaluate_policy("sensor-joint", sine, "sine-sensor-joint", "sine", sine_dir, "zmp",
                        learned);
  stage.evaluate_policy("sensor-joint", sine, "sine-sensor-joint-interval-5", "sine", sine_dir,
                        "zmp", learned, every_fifth);

  nlohmann::ordered_json summary;
  summary["course_cm"] = 100.0 * options.course_m;
  summary["seed"] = options.seed;
  summary["quick"] = options.quick;
  summary["uncertainty"] = options.uncertainty;
  summary["gaitcoach"] = version();
  summary["commit"] = git_commit();
  summary["policies"] = stage.policies;
  write_file_atomic(layout.summary(), summary.dump(2) + "\n");
  log("wrote " + layout.summary().string());
  return summary;
}

}  // namespace gaitcoach::controller
