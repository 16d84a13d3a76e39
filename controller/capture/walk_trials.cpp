#include "controller/capture/walk_trials.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "controller/evaluation/parallel.hpp"
#include "controller/loop/trial_loop.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "reports/results.hpp"

namespace gaitcoach::controller {
namespace {

// Tracks how far a planted sole moves while it stays in contact.
class SlipMeter {
 public:
  void update(bool contact, const Eigen::Vector3d& sole) {
    if (contact) {
      if (cycles_ == 0) anchor_ = sole.head<2>();
      // Touch-down and lift-off cycles roll the sole; judge the planted part only.
      if (cycles_ >= 2) current_max_ = std::max(current_max_, (sole.head<2>() - anchor_).norm());
      ++cycles_;
    } else {
      finish();
    }
  }
  void finish() {
    if (cycles_ >= 5) phases_mm_.push_back(1000.0 * current_max_);
    cycles_ = 0;
    current_max_ = 0.0;
  }
  const std::vector<double>& phases_mm() const { return phases_mm_; }

 private:
  int cycles_ = 0;
  Eigen::Vector2d anchor_ = Eigen::Vector2d::Zero();
  double current_max_ = 0.0;
  std::vector<double> phases_mm_;
};

}  // namespace

namespace {

// A walk engine's trial: asked to stop once the torso has covered the distance (or at the time
// limit), ended when it is back to standing (or the time to stop is up), or by a fall.
class WalkTrialStop : public StopRule {
 public:
  WalkTrialStop(WalkEngine& engine, const WalkTrialSpec& spec, const Observation& start)
      : truth(start), engine_(engine), spec_(spec), start_(start) {}

  bool stop_after_read(const LoopCycle& cycle) override {
    truth = *cycle.seen;
    if (truth.fallen) {
      fell = true;
      return true;
    }
    const double covered = truth.torso_position_m.x() - start_.torso_position_m.x();
    const double time_s = cycle.frame.time_s;
    if (stop_requested_at < 0 && (covered >= spec_.distance_m || time_s >= spec_.max_time_s)) {
      engine_.request_stop();
      stop_requested_at = time_s;
    }
    return false;
  }
  bool stop_after_write(const LoopCycle& cycle) override {
    return stop_requested_at >= 0 &&
           (engine_.stopped() || cycle.frame.time_s - stop_requested_at > spec_.stop_time_s);
  }

  Observation truth;  // the last cycle's
  bool fell = false;
  double stop_requested_at = -1.0;

 private:
  WalkEngine& engine_;
  const WalkTrialSpec& spec_;
  const Observation& start_;
};

}  // namespace

WalkTrialOutcome run_walk_trial(ObservedRobot& robot, WalkEngine& engine, const WalkTrialSpec& spec,
                                std::uint64_t seed) {
  WalkTrialOutcome out;
  out.seed = seed;
  TrialRecorder recorder(engine);
  SlipMeter slip[2];
  const Observation start = robot.observe();
  WalkTrialStop stop(engine, spec, start);
  double first_step_at = -1.0;
  double z_min = 1e9, z_max = -1e9;
  bool previous_single_support = false;
  // The gait's measures, while the engine walks and has not been asked to stop.
  const CycleObserver measure = [&](const LoopCycle& c) {
    if (!c.written) return;
    const Observation& truth = *c.seen;
    const auto phase = engine.phase();
    if (phase && first_step_at < 0) first_step_at = c.frame.time_s;
    if (spec.record) out.record.push_back(recorder.record(c));
    if (phase && stop.stop_requested_at < 0) {
      z_min = std::min(z_min, truth.torso_position_m.z());
      z_max = std::max(z_max, truth.torso_position_m.z());
      slip[0].update(truth.left_contact, truth.left_sole_m);
      slip[1].update(truth.right_contact, truth.right_sole_m);
      const bool single_support = truth.left_contact != truth.right_contact;
      if (single_support && !previous_single_support) ++out.single_support_phases;
      previous_single_support = single_support;
    }
  };
  run_watched_trial_loop(robot, engine, stop, {measure});
  const Observation& truth = stop.truth;
  const double stop_requested_at = stop.stop_requested_at;
  out.fell = stop.fell;
  slip[0].finish();
  slip[1].finish();
  out.duration_s = truth.time_s;
  out.distance_m = truth.torso_position_m.x() - start.torso_position_m.x();
  out.lateral_drift_m = truth.torso_position_m.y() - start.torso_position_m.y();
  out.completed = !out.fell && stop_requested_at >= 0 && out.distance_m >= spec.distance_m - 1e-9 &&
                  engine.stopped();
  if (first_step_at >= 0) {
    const double end = stop_requested_at >= 0 ? stop_requested_at : truth.time_s;
    out.walking_time_s = std::max(0.0, end - first_step_at);
    if (out.walking_time_s > 0) out.mean_speed_mps = out.distance_m / out.walking_time_s;
  }
  std::vector<double> phases = slip[0].phases_mm();
  phases.insert(phases.end(), slip[1].phases_mm().begin(), slip[1].phases_mm().end());
  if (!phases.empty()) {
    out.median_foot_slip_mm = quantile(phases, 0.5);
    out.p95_foot_slip_mm = quantile(phases, 0.95);
  }
  out.torso_height_range_m = z_max > z_min ? z_max - z_min : 0.0;
  out.recorded = spec.record;
  return out;
}

std::vector<WalkTrialOutcome> run_walk_trials(
    const RobotFactory& factory, const WalkTrialSpec& spec, const std::vector<std::uint64_t>& seeds,
    int threads, const std::function<void(std::size_t, std::size_t)>& progress,
    WalkTrialStore* store) {
  std::vector<WalkTrialOutcome> outcomes(seeds.size());
  std::vector<std::size_t> missing;
  std::size_t wanted = seeds.size();  // the trials kept or run here
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    std::optional<WalkTrialOutcome> kept = store ? store->kept(i) : std::nullopt;
    if (kept) {
      outcomes[i] = std::move(*kept);
    } else if (!store || store->wanted(i)) {
      missing.push_back(i);
    } else {
      outcomes[i].seed = seeds[i];
      --wanted;
    }
  }
  std::mutex progress_mutex;
  std::size_t done = wanted - missing.size();
  if (progress && done > 0) progress(done, wanted);
  std::vector<WalkTrialOutcome> ran =
      parallel_map<WalkTrialOutcome>(missing.size(), threads, [&](std::size_t k) {
        const std::size_t i = missing[k];
        auto robot = factory(seeds[i]);
        auto engine = make_walk_engine(spec.engine);
        WalkTrialOutcome outcome = run_walk_trial(*robot, *engine, spec, seeds[i]);
        if (store) {
          store->keep(i, outcome);
          std::vector<TrialRecord>().swap(outcome.record);
        }
        if (progress) {
          std::lock_guard lock(progress_mutex);
          progress(++done, wanted);
        }
        return outcome;
      });
  for (std::size_t k = 0; k < missing.size(); ++k) outcomes[missing[k]] = std::move(ran[k]);
  return outcomes;
}

}  // namespace gaitcoach::controller
