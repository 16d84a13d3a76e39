#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "controller/walk/walk_engine.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

struct WalkTrialSpec {
  WalkEngineOptions engine;
  double distance_m = 3.0;    // walk until the torso has covered this, then stop cleanly
  double max_time_s = 120.0;  // give up after this much simulated time
  double stop_time_s = 4.0;   // time allowed for coming back to standing
  bool record = true;
};

struct WalkTrialOutcome {
  std::uint64_t seed = 0;
  double distance_m = 0.0;  // torso ground-truth displacement along x
  bool fell = false;
  bool completed = false;  // covered the distance and came back to standing without falling
  double duration_s = 0.0;
  double walking_time_s = 0.0;  // from the first step to the request to stop
  double mean_speed_mps = 0.0;
  double lateral_drift_m = 0.0;
  int single_support_phases = 0;
  double median_foot_slip_mm = 0.0;  // per stance phase: how far the planted sole moved
  double p95_foot_slip_mm = 0.0;
  double torso_height_range_m = 0.0;  // max - min while walking
  bool recorded = false;              // spec.record: every control cycle written is in `record`
  std::vector<TrialRecord> record;    // written in the CSV form TrialCsv::kWalk
};

WalkTrialOutcome run_walk_trial(ObservedRobot& robot, WalkEngine& engine, const WalkTrialSpec& spec,
                                std::uint64_t seed);

// Where walk trials are kept as each ends, and found when an earlier run, killed, had finished
// them (capture/walk_recording.hpp keeps them on disk).
class WalkTrialStore {
 public:
  virtual ~WalkTrialStore() = default;
  // Trial `index` as an earlier run kept it (its record left in the store), or nullopt.
  virtual std::optional<WalkTrialOutcome> kept(std::size_t index) const = 0;
  // Called from the thread that ran the trial, as it ends; trials end in any order.
  virtual void keep(std::size_t index, const WalkTrialOutcome& outcome) = 0;
  // Whether trial `index`, when not kept, is to be run now (a shard runs its own range).
  virtual bool wanted(std::size_t /*index*/) const { return true; }
};

// Seeded trials in parallel; outcomes in seed order, identical at any thread count. With a
// store, the trials it kept are not run again and every trial run is handed to it as it ends;
// a trial's record is then in the store, not in the outcome. A trial neither kept nor wanted
// is not run: its outcome holds only its seed.
std::vector<WalkTrialOutcome> run_walk_trials(
    const RobotFactory& factory, const WalkTrialSpec& spec, const std::vector<std::uint64_t>& seeds,
    int threads, const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    WalkTrialStore* store = nullptr);

}  // namespace gaitcoach::controller
