#include "controller/demonstration/demonstration_session.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/loop/trial_loop.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"

namespace gaitcoach::controller {

namespace {

void check_spec(const WalkCycle& cycle, const DemonstrateSpec& spec) {
  if (cycle.T() == 0) throw InputError("demonstrate: the walk cycle is empty");
  if (spec.sessions < 1) throw InputError("demonstrate: need at least one session");
  if (!(std::isfinite(spec.minutes) && spec.minutes > 0)) {
    throw InputError("demonstrate: a session must last a positive number of minutes");
  }
  if (!(spec.course_m > 0)) throw InputError("demonstrate: the field must be longer than 0 m");
  if (spec.smoothing_window < 1) {
    throw InputError("demonstrate: the smoothing window must be at least one control cycle");
  }
}

// What the teacher of a run sees and the run's clock, as the run's stop rule reads them after
// each read; the teaching controller hands them to the teacher.
struct RunSight {
  const Observation* seen = nullptr;
  double time_s = 0.0;  // since the run began
};

// The cycle played with the teacher's correction: every control cycle the teacher sees the
// robot and corrects; once the player has a cycle position, the correction is applied to the
// cycle's command by apply(q, correction) and recorded in `out` as a Point <t, S, C> with where
// it came from. A cycle in which the teacher asks for anything records nothing (the run's stop
// rule ends the run before its write).
template <typename Point, typename AnyTeacher, typename Apply>
class TeachingController : public CycleController {
 public:
  using Correction = decltype(Point::correction);
  TeachingController(const WalkCycle& cycle, double cycle_s, const DemonstrateSpec& spec,
                     AnyTeacher& teacher, const Apply& apply, const RunSight& sight,
                     const DemonstrationRun& run, std::vector<Point>& out)
      : player_(cycle, cycle_s, spec.playback),
        smoother_(spec.smoothing_window),
        teacher_(teacher),
        apply_(apply),
        sight_(sight),
        run_(run),
        out_(out) {}

  JointCommand step(const SensorFrame& frame) override {
    // S as Algorithm 1 smooths it when the policy runs: the same smoother, the same numbers.
    const auto reading = sensor_channels(frame);
    const auto& mean = smoother_.add(reading);
    smoothed_ = {mean[kAccX], mean[kAccY]};
    JointArray<double> q = player_.next(frame);
    correction_ = teacher_.correct(*sight_.seen, sight_.time_s);
    request_ = teacher_.request();
    if (request_ == teacher::TeacherRequest::kNone && player_.position() >= 0) {
      q = apply_(q, correction_);
      out_.push_back(recorded_point(player_.position(), smoothed_, {reading[kAccX], reading[kAccY]},
                                    correction_, run_.session, run_.run, sight_.time_s));
    }
    return full_stiffness(q);
  }
  int cycle_position() const override { return player_.position(); }

  teacher::TeacherRequest request() const { return request_; }
  const std::array<double, 2>& smoothed() const { return smoothed_; }
  const Correction& correction() const { return correction_; }

 private:
  CyclePlayer player_;
  SensorSmoother smoother_;
  AnyTeacher& teacher_;
  const Apply& apply_;
  const RunSight& sight_;
  const DemonstrationRun& run_;
  std::vector<Point>& out_;
  std::array<double, 2> smoothed_{};
  Correction correction_;
  teacher::TeacherRequest request_ = teacher::TeacherRequest::kNone;
};

// A run's end: the robot falls, reaches the end of the field, the session runs out, the sensor
// stream fails, or the teacher asks. Keeps the run's log and what the teacher sees.
class DemonstrationStop : public StopRule {
 public:
  DemonstrationStop(const DemonstrateSpec& spec, const Observation& start, double remaining_s,
                    std::function<teacher::TeacherRequest()> request, DemonstrationRun& run,
                    RunSight& sight, bool& session_over, bool& recording_over)
      : spec_(spec),
        start_(start),
        remaining_s_(remaining_s),
        request_(std::move(request)),
        run_(run),
        sight_(sight),
        session_over_(session_over),
        recording_over_(recording_over) {}

  bool stop_after_read(const LoopCycle& cycle) override {
    if (!started_) start_time_s_ = cycle.frame.time_s;
    started_ = true;
    const Observation& seen = *cycle.seen;
    const double time_s = cycle.frame.time_s - start_time_s_;
    sight_ = {cycle.seen, time_s};
    run_.duration_s = time_s;
    run_.distance_m = seen.torso_position_m.x() - start_.torso_position_m.x();
    if (seen.fallen) {
      run_.fell = true;
      run_.fall_time_s = time_s;
      return true;
    }
    if (run_.distance_m >= spec_.course_m) {
      run_.reached_course_end = true;
      return true;
    }
    if (time_s >= remaining_s_) {
      session_over_ = true;
      return true;
    }
    return cycle.frame.status != FrameStatus::kOk;
  }
  bool stop_before_write(const LoopCycle&) override {
    const teacher::TeacherRequest request = request_();
    if (request == teacher::TeacherRequest::kNone) return false;
    run_.ended_by_teacher = true;
    session_over_ = request != teacher::TeacherRequest::kEndRun;
    recording_over_ = request == teacher::TeacherRequest::kEndRecording;
    return true;
  }

 private:
  const DemonstrateSpec& spec_;
  const Observation& start_;
  double remaining_s_;
  std::function<teacher::TeacherRequest()> request_;
  DemonstrationRun& run_;
  RunSight& sight_;
  bool& session_over_;
  bool& recording_over_;
  bool started_ = false;
  double start_time_s_ = 0.0;
};

// One run: until the robot falls, reaches the end of the field or the session runs out
// (DemonstrationStop), the cycle played by a TeachingController. The points it records carry
// their time to the fall when the run falls. Sets session_over when the run ended because the
// session's time ran out or the teacher ended the session, recording_over when the teacher ended
// the recording.
template <typename Point, typename AnyTeacher, typename Apply>
DemonstrationRun run_once(const WalkCycle& cycle, ObservedRobot& robot, AnyTeacher& teacher,
                          const Apply& apply, const DemonstrateSpec& spec, double remaining_s,
                          DemonstrationRun run, std::vector<Point>& out, bool& session_over,
                          bool& recording_over, const DemonstrateObserver& observe) {
  teacher.reset(run.seed);
  const std::size_t first_point = out.size();
  const Observation start = robot.observe();
  RunSight sight;
  TeachingController<Point, AnyTeacher, Apply> controller(cycle, robot.cycle_s(), spec, teacher,
                                                          apply, sight, run, out);
  DemonstrationStop stop(
      spec, start, remaining_s, [&controller] { return controller.request(); }, run, sight,
      session_over, recording_over);
  std::vector<CycleObserver> observers;
  if (observe) {
    observers.push_back([&](const LoopCycle& c) {
      if (!c.written) return;
      DemonstrateCycle shown;
      shown.session = run.session;
      shown.run = run.run;
      shown.time_s = sight.time_s;
      shown.t = controller.cycle_position();
      shown.sensors = controller.smoothed();
      shown.correction = controller.correction().as_array();
      observe(shown);
    });
  }
  run_watched_trial_loop(robot, controller, stop, observers);
  run.points = static_cast<long>(out.size() - first_point);
  if (run.fell) {
    for (std::size_t i = first_point; i < out.size(); ++i) {
      auto& d = out[i];
      d.time_to_fall_s = std::max(0.0, run.fall_time_s - d.time_s);
    }
  }
  return run;
}

// Both interfaces' recordings: sessions of runs on seeds spec.seed onward until each session's
// minutes are used, the points appended to `points`.
template <typename Point, typename AnyTeacher, typename Apply>
std::vector<DemonstrationRun> record_sessions(const WalkCycle& cycle, const RobotFactory& factory,
                                              AnyTeacher& teacher, const Apply& apply,
                                              const DemonstrateSpec& spec,
                                              const DemonstrateProgress& progress,
                                              const DemonstrateObserver& observe,
                                              std::vector<Point>& points) {
  check_spec(cycle, spec);
  std::vector<DemonstrationRun> runs;
  const double budget_s = 60.0 * spec.minutes;
  std::uint64_t next_seed = spec.seed;
  bool recording_over = false;
  for (int session = 0; session < spec.sessions && !recording_over; ++session) {
    double used_s = 0.0;
    bool session_over = false;
    for (int run = 0; !session_over && used_s < budget_s; ++run) {
      DemonstrationRun r;
      r.session = session;
      r.run = run;
      r.seed = next_seed++;
      auto robot = factory(r.seed);
      r = run_once(cycle, *robot, teacher, apply, spec, budget_s - used_s, r, points, session_over,
                   recording_over, observe);
      // A robot that cannot take a single cycle would loop forever; count at least one.
      used_s += std::max(r.duration_s, robot->cycle_s());
      runs.push_back(r);
      if (progress) progress(session, std::min(used_s, budget_s), budget_s, points.size());
    }
  }
  return runs;
}

}  // namespace

int falls(const std::vector<DemonstrationRun>& runs) {
  int n = 0;
  for (const auto& r : runs) n += r.fell ? 1 : 0;
  return n;
}

DemonstrationRecording record_demonstrations(const WalkCycle& cycle, const RobotFactory& factory,
                                             teacher::Teacher& teacher,
                                             const NaoKinematics& kinematics,
                                             const DemonstrateSpec& spec,
                                             const DemonstrateProgress& progress,
                                             const DemonstrateObserver& observe) {
  DemonstrationRecording recording;
  const auto through_feet = [&](const JointArray<double>& q, const FootCorrection& c) {
    return apply_foot_correction(kinematics, q, c);
  };
  recording.runs = record_sessions(cycle, factory, teacher, through_feet, spec, progress, observe,
                                   recording.demonstrations.points);
  return recording;
}

HipDemonstrationRecording record_joint_demonstrations(const WalkCycle& cycle,
                                                      const RobotFactory& factory,
                                                      teacher::HipTeacher& teacher,
                                                      const DemonstrateSpec& spec,
                                                      const DemonstrateProgress& progress,
                                                      const DemonstrateObserver& observe) {
  HipDemonstrationRecording recording;
  recording.runs = record_sessions(cycle, factory, teacher, apply_hip_correction, spec, progress,
                                   observe, recording.demonstrations);
  return recording;
}

nlohmann::json teacher_watch_info(std::size_t runs, std::uint64_t first_seed,
                                  const std::optional<teacher::WalkingTilt>& tilt) {
  return {{"runs", runs}, {"first_seed", first_seed}, {"walking_s", tilt ? tilt->seconds : 0.0}};
}

namespace {

nlohmann::ordered_json recording_info(const std::vector<DemonstrationRun>& recorded,
                                      const std::string& teacher_name,
                                      const std::vector<std::pair<std::string, double>>& params,
                                      const DemonstrateSpec& spec, double control_dt_s, int T) {
  nlohmann::ordered_json info;
  info["teacher"] = teacher_name;
  nlohmann::ordered_json parameters = nlohmann::ordered_json::object();
  for (const auto& [name, value] : params) parameters[name] = value;
  info["teacher_parameters"] = parameters;
  info["minutes"] = spec.minutes;
  info["seed"] = spec.seed;
  info["course_m"] = spec.course_m;
  info["smoothing_window"] = spec.smoothing_window;
  info["control_dt_s"] = control_dt_s;
  info["cycle_T"] = T;
  double simulated_s = 0.0;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const auto& r : recorded) {
    simulated_s += r.duration_s;
    nlohmann::ordered_json j;
    j["session"] = r.session;
    j["run"] = r.run;
    j["seed"] = r.seed;
    j["duration_s"] = r.duration_s;
    j["distance_m"] = r.distance_m;
    j["fell"] = r.fell;
    j["reached_course_end"] = r.reached_course_end;
    // Only when it happened: the synthetic teacher's logs stay as they were.
    if (r.ended_by_teacher) j["ended_by_teacher"] = true;
    j["points"] = r.points;
    runs.push_back(j);
  }
  info["simulated_s"] = simulated_s;
  info["run_log"] = runs;
  return info;
}

}  // namespace

DemoDirectory demo_directory(const DemonstrationRecording& recording,
                             const teacher::Teacher& teacher, const DemonstrateSpec& spec,
                             double control_dt_s, int T, const std::filesystem::path& cycle_dir) {
  DemoDirectory demo;
  demo.demonstrations = recording.demonstrations;
  demo.cycle_dir = cycle_dir;
  demo.info =
      recording_info(recording.runs, teacher.name(), teacher.parameters(), spec, control_dt_s, T);
  return demo;
}

DemoDirectory demo_directory(const HipDemonstrationRecording& recording,
                             const teacher::HipTeacher& teacher, const DemonstrateSpec& spec,
                             double control_dt_s, int T, const std::filesystem::path& cycle_dir) {
  DemoDirectory demo;
  demo.interface = DemoInterface::kJoints;
  demo.joint_demonstrations = recording.demonstrations;
  demo.cycle_dir = cycle_dir;
  demo.info =
      recording_info(recording.runs, teacher.name(), teacher.parameters(), spec, control_dt_s, T);
  return demo;
}

std::filesystem::path relative_cycle_dir(const std::filesystem::path& demo_dir,
                                         const std::filesystem::path& cycle_dir) {
  const auto cycle = std::filesystem::absolute(cycle_dir).lexically_normal();
  const auto demo = std::filesystem::absolute(demo_dir).lexically_normal();
  const auto relative = cycle.lexically_relative(demo);
  return relative.empty() ? cycle : relative;
}

}  // namespace gaitcoach::controller
