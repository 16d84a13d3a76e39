#include "controller/demonstration/teach_on_robot.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <thread>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"

namespace gaitcoach::controller {
namespace {

// What a run's controller tells the loop around run_policy.
struct RunState {
  std::atomic<bool> stop{false};
  teacher::TeacherRequest request = teacher::TeacherRequest::kNone;
  double time_s = 0.0;  // the last step's, since the controller began
  bool out_of_time = false;
};

// The person sees the robot with their own eyes; the teacher is handed only the clock and the
// inertial unit's torso angles.
Observation seen_from(const SensorFrame& frame, double time_s) {
  Observation o;
  o.time_s = time_s;
  o.torso_roll_rad = frame.torso_angle_rad[0];
  o.torso_pitch_rad = frame.torso_angle_rad[1];
  return o;
}

template <typename Point, typename AnyTeacher, typename Apply>
class RobotTeachingController : public CycleController {
 public:
  RobotTeachingController(const WalkCycle& cycle, double cycle_s, const RobotDemonstrateSpec& spec,
                          AnyTeacher& teacher, const Apply& apply, const DemonstrationRun& run,
                          double remaining_s, std::vector<Point>& out, RunState& state,
                          const DemonstrateObserver& observe)
      : player_(cycle, cycle_s, spec.playback),
        smoother_(spec.smoothing_window),
        teacher_(teacher),
        apply_(apply),
        run_(run),
        remaining_s_(remaining_s),
        out_(out),
        state_(state),
        observe_(observe) {}

  JointCommand step(const SensorFrame& frame) override {
    if (!start_s_) start_s_ = frame.time_s;
    const double time_s = frame.time_s - *start_s_;
    state_.time_s = time_s;
    const auto reading = sensor_channels(frame);
    const auto& mean = smoother_.add(reading);
    const std::array<double, 2> smoothed{mean[kAccX], mean[kAccY]};
    JointArray<double> q = player_.next(frame);
    const auto correction = teacher_.correct(seen_from(frame, time_s), time_s);
    if (const teacher::TeacherRequest r = teacher_.request(); r != teacher::TeacherRequest::kNone) {
      state_.request = r;
      state_.stop.store(true);
    }
    if (time_s >= remaining_s_) {
      state_.out_of_time = true;
      state_.stop.store(true);
    }
    if (player_.position() >= 0) {
      q = apply_(q, correction);
      out_.push_back(recorded_point(player_.position(), smoothed, {reading[kAccX], reading[kAccY]},
                                    correction, run_.session, run_.run, time_s));
    }
    if (observe_) {
      DemonstrateCycle c;
      c.session = run_.session;
      c.run = run_.run;
      c.time_s = time_s;
      c.t = player_.position();
      c.sensors = smoothed;
      c.correction = correction.as_array();
      observe_(c);
    }
    return full_stiffness(q);
  }
  int cycle_position() const override { return player_.position(); }

 private:
  CyclePlayer player_;
  SensorSmoother smoother_;
  AnyTeacher& teacher_;
  const Apply& apply_;
  const DemonstrationRun& run_;
  double remaining_s_;
  std::vector<Point>& out_;
  RunState& state_;
  const DemonstrateObserver& observe_;
  std::optional<double> start_s_;
};

template <typename Point, typename AnyTeacher, typename Apply>
class TeachingPolicy : public WalkPolicy {
 public:
  TeachingPolicy(const WalkCycle& cycle, const RobotDemonstrateSpec& spec, AnyTeacher& teacher,
                 const Apply& apply, const DemonstrationRun& run, double remaining_s,
                 std::vector<Point>& out, RunState& state, const DemonstrateObserver& observe)
      : cycle_(cycle),
        spec_(spec),
        teacher_(teacher),
        apply_(apply),
        run_(run),
        remaining_s_(remaining_s),
        out_(out),
        state_(state),
        observe_(observe) {}
  std::string name() const override { return "teaching (" + teacher_.name() + ")"; }
  std::unique_ptr<CycleController> start(double cycle_s) const override {
    return std::make_unique<RobotTeachingController<Point, AnyTeacher, Apply>>(
        cycle_, cycle_s, spec_, teacher_, apply_, run_, remaining_s_, out_, state_, observe_);
  }

 private:
  const WalkCycle& cycle_;
  const RobotDemonstrateSpec& spec_;
  AnyTeacher& teacher_;
  const Apply& apply_;
  const DemonstrationRun& run_;
  double remaining_s_;
  std::vector<Point>& out_;
  RunState& state_;
  const DemonstrateObserver& observe_;
};

bool is_fall(SafetyReason r) {
  return r == SafetyReason::kFallRoll || r == SafetyReason::kFallPitch;
}

template <typename Point, typename AnyTeacher, typename Apply>
std::vector<DemonstrationRun> record_runs(RobotInterface& robot, const WalkCycle& cycle,
                                          AnyTeacher& teacher, const Apply& apply,
                                          const RobotDemonstrateSpec& spec, const WaitForRun& wait,
                                          const DemonstrateObserver& observe,
                                          RobotDemonstration* how, std::vector<Point>& points) {
  if (cycle.T() == 0) throw InputError("demonstrate: the walk cycle is empty");
  if (!(std::isfinite(spec.minutes) && spec.minutes > 0)) {
    throw InputError("demonstrate: a session must last a positive number of minutes");
  }
  if (spec.smoothing_window < 1) {
    throw InputError("demonstrate: the smoothing window must be at least one control cycle");
  }
  std::vector<DemonstrationRun> runs;
  const double budget_s = 60.0 * spec.minutes;
  double used_s = 0.0;
  for (int index = 0; used_s < budget_s; ++index) {
    if (!wait()) break;
    DemonstrationRun run;
    run.run = index;
    run.distance_m = std::numeric_limits<double>::quiet_NaN();
    RunState state;
    teacher.reset(run.seed);
    const std::size_t first_point = points.size();
    const TeachingPolicy<Point, AnyTeacher, Apply> policy(
        cycle, spec, teacher, apply, run, budget_s - used_s, points, state, observe);
    RunOptions options = spec.run;
    options.stop = &state.stop;
    const RunSummary summary = run_policy(robot, policy, options);
    if (how) how->summaries.push_back(summary);

    run.duration_s = state.time_s;
    run.points = static_cast<long>(points.size() - first_point);
    run.fell = summary.end == RunEnd::kSafeState && is_fall(summary.fault.reason);
    run.ended_by_teacher = summary.end == RunEnd::kStopRequest && !state.out_of_time;
    if (run.fell) {
      run.fall_time_s = run.duration_s;
      for (std::size_t i = first_point; i < points.size(); ++i) {
        points[i].time_to_fall_s = std::max(0.0, run.fall_time_s - points[i].time_s);
      }
    }
    runs.push_back(run);
    used_s += run.duration_s;
    const bool fault = summary.end == RunEnd::kSafeState && !run.fell;
    if (fault || summary.end == RunEnd::kStopSignal ||
        state.request == teacher::TeacherRequest::kEndSession ||
        state.request == teacher::TeacherRequest::kEndRecording) {
      break;
    }
  }
  return runs;
}

template <typename AnyTeacher>
bool wait_for(AnyTeacher& teacher, double poll_s) {
  using Clock = std::chrono::steady_clock;
  teacher.reset(0);
  const auto start = Clock::now();
  const Observation nothing;
  while (!stop_signal_received()) {
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    teacher.correct(nothing, t);
    switch (teacher.request()) {
      case teacher::TeacherRequest::kEndRun:
        return true;
      case teacher::TeacherRequest::kEndSession:
      case teacher::TeacherRequest::kEndRecording:
        return false;
      case teacher::TeacherRequest::kNone:
        break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return false;
}

}  // namespace

DemonstrationRecording record_demonstrations_on_robot(
    RobotInterface& robot, const WalkCycle& cycle, teacher::Teacher& teacher,
    const NaoKinematics& kinematics, const RobotDemonstrateSpec& spec, const WaitForRun& wait,
    const DemonstrateObserver& observe, RobotDemonstration* how) {
  DemonstrationRecording recording;
  const auto through_feet = [&](const JointArray<double>& q, const FootCorrection& c) {
    return apply_foot_correction(kinematics, q, c);
  };
  recording.runs = record_runs(robot, cycle, teacher, through_feet, spec, wait, observe, how,
                               recording.demonstrations.points);
  return recording;
}

HipDemonstrationRecording record_joint_demonstrations_on_robot(
    RobotInterface& robot, const WalkCycle& cycle, teacher::HipTeacher& teacher,
    const RobotDemonstrateSpec& spec, const WaitForRun& wait, const DemonstrateObserver& observe,
    RobotDemonstration* how) {
  HipDemonstrationRecording recording;
  const auto through_hips = [](const JointArray<double>& q, const HipCorrection& c) {
    return apply_hip_correction(q, c);
  };
  recording.runs = record_runs(robot, cycle, teacher, through_hips, spec, wait, observe, how,
                               recording.demonstrations);
  return recording;
}

bool wait_for_teacher(teacher::Teacher& teacher, double poll_s) {
  return wait_for(teacher, poll_s);
}
bool wait_for_teacher(teacher::HipTeacher& teacher, double poll_s) {
  return wait_for(teacher, poll_s);
}

}  // namespace gaitcoach::controller
