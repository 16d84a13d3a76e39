#include "controller/evaluation/evaluation.hpp"

#include <cmath>
#include <mutex>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/trial_record.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/loop/trial_loop.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

std::vector<std::string> record_columns(TrialRecording mode) {
  std::vector<std::string> c{"time_s",          "t",
                             "torso_x_m",       "torso_y_m",
                             "torso_z_m",       "torso_roll_rad",
                             "torso_pitch_rad", "torso_yaw_rad"};
  if (mode == TrialRecording::kFull) {
    for (Joint j : paper_joints()) c.push_back(command_column(j));
    for (Joint j : paper_joints()) c.push_back(position_column(j));
    for (const auto& name : sensor_channel_names()) c.push_back(name);
    // What the policy did with the command (empty where a policy does not do it).
    for (const char* name :
         {"corrected", "gate_open", "correction_left_x_mm", "correction_left_y_mm",
          "correction_right_x_mm", "correction_right_y_mm"}) {
      c.push_back(name);
    }
  }
  return c;
}

}  // namespace

TrialRecording trial_recording_from_string(const std::string& word) {
  if (word == "none") return TrialRecording::kNone;
  if (word == "path") return TrialRecording::kPath;
  if (word == "full") return TrialRecording::kFull;
  throw InputError("evaluation: record must be none, path or full, not '" + word + "'");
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

// The trial's record: with kPath the torso every 5th cycle and on the last, the one that ended
// the trial; with kFull every cycle written, with what the controller did.
CycleObserver trial_recorder(const EvaluationSpec& spec, const CycleController& controller,
                             CsvTable& record, long& corrected_before) {
  return [&spec, &controller, &record, &corrected_before](const LoopCycle& c) {
    const bool done = !c.written;
    if (!(spec.record == TrialRecording::kFull ||
          (spec.record == TrialRecording::kPath && (c.index % 5 == 0 || done)))) {
      return;
    }
    const Observation& o = *c.seen;
    std::vector<double> row{o.time_s,
                            static_cast<double>(controller.cycle_position()),
                            o.torso_position_m.x(),
                            o.torso_position_m.y(),
                            o.torso_position_m.z(),
                            o.torso_roll_rad,
                            o.torso_pitch_rad,
                            o.torso_yaw_rad};
    if (spec.record == TrialRecording::kFull) {
      for (Joint j : paper_joints()) row.push_back(done ? NAN : c.command.position_rad[j]);
      for (Joint j : paper_joints()) row.push_back(c.frame.joint_position_rad[j]);
      for (double v : sensor_channels(c.frame)) row.push_back(v);
      const auto corrected = controller.corrected_cycles();
      row.push_back(corrected ? static_cast<double>(*corrected > corrected_before) : NAN);
      corrected_before = corrected.value_or(0);
      const auto gate = controller.gate_open();
      row.push_back(gate ? static_cast<double>(*gate) : NAN);
      const auto C = controller.foot_correction();
      for (double mm : C ? C->as_array() : std::array<double, 4>{NAN, NAN, NAN, NAN}) {
        row.push_back(mm);
      }
    }
    if (!done || spec.record == TrialRecording::kPath) record.rows.push_back(std::move(row));
  };
}

}  // namespace

EvaluatedTrial run_evaluation_trial(CycleController& controller, ObservedRobot& robot,
                                    const EvaluationSpec& spec, std::uint64_t seed,
                                    const TrialWatch& watch) {
  EvaluatedTrial out;
  out.result.seed = seed;
  if (spec.record != TrialRecording::kNone) out.record.columns = record_columns(spec.record);
  const Observation start = robot.observe();
  EvaluationStop stop(spec, start, out, watch);
  std::optional<PerturbedController> perturbed;
  if (spec.perturbation) perturbed.emplace(controller, *spec.perturbation, out.perturbed_at_s);
  CycleController& played = perturbed ? static_cast<CycleController&>(*perturbed) : controller;
  long corrected_before = 0;
  std::vector<CycleObserver> observers;
  if (spec.record != TrialRecording::kNone) {
    observers.push_back(trial_recorder(spec, controller, out.record, corrected_before));
  }
  out.result.control_cycles = run_watched_trial_loop(robot, played, stop, observers);
  out.result.corrected_cycles = controller.corrected_cycles();
  return out;
}

EvaluationRun evaluate(const WalkPolicy& policy, const RobotFactory& factory,
                       const EvaluationSpec& spec,
                       const std::function<void(std::size_t, std::size_t)>& progress) {
  if (spec.trials < 1) throw InputError("evaluation: need at least one trial");
  if (!(spec.course_m > 0)) throw InputError("evaluation: the course must be longer than 0 m");
  std::mutex progress_mutex;
  std::size_t done = 0;
  EvaluationRun run;
  run.trials = parallel_map<EvaluatedTrial>(
      static_cast<std::size_t>(spec.trials), spec.threads, [&](std::size_t i) {
        const std::uint64_t seed = spec.seed + i;
        auto robot = factory(seed);
        auto controller = policy.start(robot->cycle_s());
        EvaluatedTrial t = run_evaluation_trial(*controller, *robot, spec, seed);
        if (progress) {
          std::lock_guard lock(progress_mutex);
          progress(++done, static_cast<std::size_t>(spec.trials));
        }
        return t;
      });
  run.evaluation.policy = policy.name();
  run.evaluation.course_cm = 100.0 * spec.course_m;
  run.evaluation.seed = spec.seed;
  for (const auto& t : run.trials) run.evaluation.trials.push_back(t.result);
  return run;
}

}  // namespace gaitcoach::controller
