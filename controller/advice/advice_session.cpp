#include "controller/advice/advice_session.hpp"

#include <cmath>
#include <sstream>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/playback/playback.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "teacher_bot/seen_trial.hpp"

namespace gaitcoach::controller {

WatchedExecution watch_execution(const WalkCycle& cycle, const RobotFactory& factory,
                                 const AdviseSpec& spec) {
  if (cycle.T() < 1) throw InputError("advise: the walk cycle is empty");
  if (spec.trials < 1) throw InputError("advise: need at least one trial per round");
  const OpenLoopPolicy policy(cycle, "advised");
  EvaluationSpec es;
  es.course_m = spec.course_m;
  es.trials = spec.trials;
  es.seed = spec.seed;
  es.threads = spec.threads;
  es.max_time_s = spec.max_time_s;
  es.record = TrialRecording::kFull;
  struct Watched {
    teacher::SeenTrial seen;
    EvaluatedTrial trial;
  };
  auto watched = parallel_map<Watched>(
      static_cast<std::size_t>(spec.trials), spec.threads, [&](std::size_t i) {
        const std::uint64_t seed = spec.seed + i;
        auto robot = factory(seed);
        auto controller = policy.start(robot->cycle_s());
        teacher::TrialWatcher watcher;
        Watched w;
        w.trial = run_evaluation_trial(*controller, *robot, es, seed,
                                       [&](const Observation& o) { watcher.see(o); });
        w.seen = watcher.summary();
        return w;
      });
  WatchedExecution out;
  for (auto& w : watched) {
    out.seen.trials.push_back(w.seen);
    out.trials.push_back(std::move(w.trial));
  }
  return out;
}

namespace {

Advice to_advice(const teacher::AdviceChoice& choice) {
  return advice_from_json({{"operator", choice.op}, {"value", choice.value}},
                          "the teacher's advice");
}

}  // namespace

AdviseResult advise_cycle(const WalkCycle& cycle, const NaoKinematics& kinematics,
                          const RobotFactory& factory, const AdviseSpec& spec,
                          const std::function<void(const std::string&)>& log) {
  teacher::AdviceTeacher teacher(spec.teacher);
  AdviseResult result;
  result.cycle = cycle;
  result.initial = watch_execution(cycle, factory, spec);
  result.final = result.initial;
  teacher.start(result.initial.seen);
  while (auto choice = teacher.advise()) {
    const Advice advice = to_advice(*choice);
    const WalkCycle advised = apply(kinematics, result.cycle, advice);
    WatchedExecution execution = watch_execution(advised, factory, spec);
    const double before = teacher.current_median_m();
    const bool kept = teacher.judge(execution.seen);
    if (log) {
      std::ostringstream line;
      line << "advice round " << teacher.rounds() << ": " << advice.text() << " (" << choice->reason
           << "): median " << before << " m -> " << execution.seen.median_distance_m() << " m, "
           << (kept ? "kept" : "dropped");
      log(line.str());
    }
    if (kept) {
      result.cycle = advised;
      result.kept.push_back(advice);
      result.final = std::move(execution);
    }
  }
  result.rounds = teacher.history();
  result.stop_reason = teacher.stop_reason();
  if (log) log("advice: stopped (" + result.stop_reason + ")");
  return result;
}

nlohmann::ordered_json to_json(const AdviseResult& result, const AdviseSpec& spec) {
  nlohmann::ordered_json j;
  j["trials_per_round"] = spec.trials;
  j["seed"] = spec.seed;
  j["course_m"] = spec.course_m;
  j["initial_median_cm"] = 100.0 * result.initial.seen.median_distance_m();
  j["final_median_cm"] = 100.0 * result.final.seen.median_distance_m();
  // Round 0 is the cycle advice started from; the report draws the rounds from this list.
  nlohmann::ordered_json rounds = nlohmann::ordered_json::array();
  nlohmann::ordered_json start;
  start["round"] = 0;
  start["operator"] = nullptr;
  start["median_cm"] = 100.0 * result.initial.seen.median_distance_m();
  start["kept"] = true;
  rounds.push_back(start);
  for (const auto& r : result.rounds) {
    nlohmann::ordered_json x;
    x["round"] = r.round;
    x["operator"] = r.advice.op;
    x["value"] = r.advice.value;
    x["unit"] = std::string(to_advice(r.advice).unit());
    x["reason"] = r.advice.reason;
    x["median_before_cm"] = 100.0 * r.median_before_m;
    x["median_cm"] = 100.0 * r.median_after_m;
    x["kept"] = r.kept;
    rounds.push_back(x);
  }
  j["rounds"] = rounds;
  j["advice"] = to_json(result.kept);
  j["stop_reason"] = result.stop_reason;
  return j;
}

SensorModel fit_sensor_model(const std::vector<EvaluatedTrial>& trials, int T, double before_fall_s,
                             int smoothing_window) {
  if (T < 1) throw InputError("sensor model: T must be at least 1");
  if (smoothing_window < 1) throw InputError("sensor model: the smoothing window must be >= 1");
  std::vector<std::array<double, kSensorChannelCount>> sum(static_cast<std::size_t>(T)),
      sum_sq(static_cast<std::size_t>(T));
  std::vector<long> count(static_cast<std::size_t>(T), 0);
  for (const auto& trial : trials) {
    const std::vector<TrialRecord>& r = trial.record;
    if (r.empty()) continue;
    const double end_s = trial.result.fell ? trial.result.time_s - before_fall_s
                                           : std::numeric_limits<double>::infinity();
    // The stable walk only, as a closed loop compares with it (CorrectionStart): from the end of
    // the player's ramp (its ramp_cycles-th return to t = 0, the swing then full) on, once the
    // smoothing window holds only readings from then.
    const int ramp_passes =
        std::max(1, static_cast<int>(std::ceil(CyclePlayer::Options{}.ramp_cycles - 1e-9)));
    int passes = 0;
    int previous = -1;
    long full_rows = 0;
    // Smoothed over every row, as the controller smooths from its first cycle.
    const std::vector<SensorReading> smoothed =
        smoothed_readings(sensor_readings(r), smoothing_window);
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (r[i].time_s > end_s) break;
      const int t = r[i].t;
      if (previous >= 0 && t >= 0 && t < previous) ++passes;
      previous = t;
      if (passes < ramp_passes || t < 0 || t >= T) continue;
      if (++full_rows < smoothing_window) continue;
      const auto k = static_cast<std::size_t>(t);
      for (std::size_t c = 0; c < kSensorChannelCount; ++c) {
        const double v = smoothed[i][c];
        sum[k][c] += v;
        sum_sq[k][c] += v * v;
      }
      ++count[k];
    }
  }
  SensorModel model;
  model.mean.assign(static_cast<std::size_t>(T), {});
  model.sigma.assign(static_cast<std::size_t>(T), {});
  for (std::size_t k = 0; k < static_cast<std::size_t>(T); ++k) {
    if (count[k] < 2) {
      throw InputError("sensor model: cycle position " + std::to_string(k) + " has " +
                       std::to_string(count[k]) +
                       " stable readings, need at least 2 (the walk fell too soon)");
    }
    const double n = static_cast<double>(count[k]);
    for (std::size_t c = 0; c < kSensorChannelCount; ++c) {
      const double mean = sum[k][c] / n;
      const double var = std::max(0.0, (sum_sq[k][c] - n * mean * mean) / (n - 1));
      model.mean[k][c] = mean;
      model.sigma[k][c] = std::sqrt(var);
    }
  }
  return model;
}

}  // namespace gaitcoach::controller
