#include "controller/evaluation/evaluation.hpp"

#include <cmath>
#include <mutex>

#include "controller/evaluation/parallel.hpp"
#include "controller/loop/trial_loop.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

TrialRecording trial_recording_from_string(const std::string& word) {
  if (word == "none") return TrialRecording::kNone;
  if (word == "path") return TrialRecording::kPath;
  if (word == "full") return TrialRecording::kFull;
  throw InputError("evaluation: record must be none, path or full, not '" + word + "'");
}

std::optional<TrialCsv> trial_csv_form(TrialRecording recording) {
  switch (recording) {
    case TrialRecording::kNone:
      return std::nullopt;
    case TrialRecording::kPath:
      return TrialCsv::kPath;
    case TrialRecording::kFull:
      return TrialCsv::kFull;
  }
  return std::nullopt;
}

FallDirection fall_direction(const Observation& o) {
  // The torso's z axis in the world, seen in the robot's heading frame.
  const Eigen::Vector3d up = o.torso_orientation * Eigen::Vector3d::UnitZ();
  const double c = std::cos(o.torso_yaw_rad), s = std::sin(o.torso_yaw_rad);
  const double forward = c * up.x() + s * up.y();
  const double left = -s * up.x() + c * up.y();
  if (std::abs(forward) >= std::abs(left)) {
    return forward >= 0 ? FallDirection::kForward : FallDirection::kBackward;
  }
  return left >= 0 ? FallDirection::kLeft : FallDirection::kRight;
}

namespace {

// An evaluation's end: a fall, the course covered, or the time limit; the tape measure of the
// trial's result, read after every read.
class EvaluationStop : public StopRule {
 public:
  EvaluationStop(const EvaluationSpec& spec, const Observation& start, EvaluatedTrial& out,
                 const TrialWatch& watch)
      : spec_(spec), start_(start), out_(out), watch_(watch) {}

  bool stop_after_read(const LoopCycle& cycle) override {
    const Observation& o = *cycle.seen;
    if (watch_) watch_(o);
    const double course_cm = 100.0 * spec_.course_m;
    const double distance_cm = 100.0 * (o.torso_position_m.x() - start_.torso_position_m.x());
    out_.result.distance_cm = std::min(distance_cm, course_cm);
    out_.result.time_s = o.time_s;
    if (o.fallen) {
      out_.result.fell = true;
      out_.result.fall_direction = fall_direction(o);
    }
    const bool finished = distance_cm >= course_cm;
    out_.timed_out = !o.fallen && !finished && o.time_s >= spec_.max_time_s;
    return o.fallen || finished || out_.timed_out;
  }

 private:
  const EvaluationSpec& spec_;
  const Observation& start_;
  EvaluatedTrial& out_;
  const TrialWatch& watch_;
};

// The controller's command with the spec's perturbation added once: on the first control cycle
// whose time is at or after the perturbation's.
class PerturbedController : public CycleController {
 public:
  PerturbedController(CycleController& inner, const JointPerturbation& perturbation,
                      std::optional<double>& applied_at_s)
      : inner_(inner), perturbation_(perturbation), applied_at_s_(applied_at_s) {}

  JointCommand step(const SensorFrame& frame) override {
    JointCommand command = inner_.step(frame);
    if (!applied_at_s_ && frame.time_s >= perturbation_.time_s) {
      command.position_rad[perturbation_.joint] += perturbation_.delta_rad;
      applied_at_s_ = frame.time_s;
    }
    return command;
  }
  int cycle_position() const override { return inner_.cycle_position(); }
  std::optional<double> phase() const override { return inner_.phase(); }
  std::optional<long> corrected_cycles() const override { return inner_.corrected_cycles(); }
  std::optional<FootCorrection> foot_correction() const override {
    return inner_.foot_correction();
  }
  std::optional<bool> gate_open() const override { return inner_.gate_open(); }

 private:
  CycleController& inner_;
  const JointPerturbation& perturbation_;
  std::optional<double>& applied_at_s_;
};

// The trial's record: with kPath every 5th cycle and the last, the one that ended the trial;
// with kFull every cycle written.
CycleObserver trial_recorder(TrialRecording recording, TrialRecorder& recorder,
                             std::vector<TrialRecord>& record) {
  return [recording, &recorder, &record](const LoopCycle& c) {
    const bool kept = recording == TrialRecording::kFull
                          ? c.written
                          : recording == TrialRecording::kPath && (c.index % 5 == 0 || !c.written);
    if (kept) record.push_back(recorder.record(c));
  };
}

}  // namespace

EvaluatedTrial run_evaluation_trial(CycleController& controller, ObservedRobot& robot,
                                    const EvaluationSpec& spec, std::uint64_t seed,
                                    const TrialWatch& watch) {
  EvaluatedTrial out;
  out.result.seed = seed;
  out.recording = spec.record;
  const Observation start = robot.observe();
  EvaluationStop stop(spec, start, out, watch);
  std::optional<PerturbedController> perturbed;
  if (spec.perturbation) perturbed.emplace(controller, *spec.perturbation, out.perturbed_at_s);
  CycleController& played = perturbed ? static_cast<CycleController&>(*perturbed) : controller;
  TrialRecorder recorder(controller);
  std::vector<CycleObserver> observers;
  if (spec.record != TrialRecording::kNone) {
    observers.push_back(trial_recorder(spec.record, recorder, out.record));
  }
  out.result.control_cycles = run_watched_trial_loop(robot, played, stop, observers);
  out.result.corrected_cycles = controller.corrected_cycles();
  return out;
}

EvaluationRun evaluate(const WalkPolicy& policy, const RobotFactory& factory,
                       const EvaluationSpec& spec,
                       const std::function<void(std::size_t, std::size_t)>& progress,
                       TrialStore* store) {
  if (spec.trials < 1) throw InputError("evaluation: need at least one trial");
  if (!(spec.course_m > 0)) throw InputError("evaluation: the course must be longer than 0 m");
  const auto n = static_cast<std::size_t>(spec.trials);
  EvaluationRun run;
  run.trials.resize(n);
  std::vector<std::size_t> missing;
  std::size_t n_wanted = n;  // the trials kept or run here
  for (std::size_t i = 0; i < n; ++i) {
    std::optional<EvaluatedTrial> kept = store ? store->kept(i) : std::nullopt;
    if (kept) {
      run.trials[i] = std::move(*kept);
    } else if (!store || store->wanted(i)) {
      missing.push_back(i);
    } else {
      run.trials[i].result.seed = spec.seed + i;
      --n_wanted;
    }
  }
  std::mutex progress_mutex;
  std::size_t done = n_wanted - missing.size();
  if (progress && done > 0) progress(done, n_wanted);
  std::vector<EvaluatedTrial> ran =
      parallel_map<EvaluatedTrial>(missing.size(), spec.threads, [&](std::size_t k) {
        const std::size_t i = missing[k];
        const std::uint64_t seed = spec.seed + i;
        auto robot = factory(seed);
        auto controller = policy.start(robot->cycle_s());
        EvaluatedTrial t = run_evaluation_trial(*controller, *robot, spec, seed);
        if (store) {
          store->keep(i, t);
          std::vector<TrialRecord>().swap(t.record);
        }
        if (progress) {
          std::lock_guard lock(progress_mutex);
          progress(++done, n_wanted);
        }
        return t;
      });
  for (std::size_t k = 0; k < missing.size(); ++k) run.trials[missing[k]] = std::move(ran[k]);
  run.evaluation.policy = policy.name();
  run.evaluation.course_cm = 100.0 * spec.course_m;
  run.evaluation.seed = spec.seed;
  for (const auto& t : run.trials) run.evaluation.trials.push_back(t.result);
  return run;
}

}  // namespace gaitcoach::controller
