#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "controller/cycle/policy.hpp"
#include "controller/evaluation/joint_perturbation.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "reports/results.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// What a trial keeps of its control cycles: nothing; the torso's path (every 5th cycle and the
// last); or every cycle with the 12 Joints' commands and positions, the sensors, the gate and
// the correction.
enum class TrialRecording { kNone, kPath, kFull };
// "none", "path", "full"; throws InputError on another word.
TrialRecording trial_recording_from_string(const std::string& word);
// The file a recording makes of a trial: kPath, kFull; none for kNone.
std::optional<TrialCsv> trial_csv_form(TrialRecording recording);

// The papers' yardstick: distance walked before falling, over seeded trials.
struct EvaluationSpec {
  double course_m = 11.3;  // the longest distance of the papers' field
  int trials = 10;
  std::uint64_t seed = 1;  // trial i runs with seed + i
  int threads = 1;
  double max_time_s = 600.0;  // a trial that neither falls nor finishes stops here
  TrialRecording record = TrialRecording::kPath;
  // One joint command changed once in every trial (`evaluate --perturb`); none: the commands
  // as the policy gives them.
  std::optional<JointPerturbation> perturbation;
};

struct EvaluatedTrial {
  TrialResult result;
  bool timed_out = false;
  // When the spec's perturbation was applied: the time of that control cycle; nullopt when
  // there is none or the trial ended before its time.
  std::optional<double> perturbed_at_s;
  // What the spec's recording kept of the trial's control cycles, written in the CSV form
  // trial_csv_form(recording).
  TrialRecording recording = TrialRecording::kNone;
  std::vector<TrialRecord> record;
};

struct EvaluationRun {
  Evaluation evaluation;
  std::vector<EvaluatedTrial> trials;
};

// Where an evaluation keeps each trial as it ends, and finds the trials an earlier run of the
// same evaluation, killed, had finished (study/trial_set_output.hpp keeps them on disk).
class TrialStore {
 public:
  virtual ~TrialStore() = default;
  // Trial `index` as an earlier run kept it (its record left in the store), or nullopt.
  virtual std::optional<EvaluatedTrial> kept(std::size_t index) const = 0;
  // Called from the thread that ran the trial, as it ends; trials end in any order.
  virtual void keep(std::size_t index, const EvaluatedTrial& trial) = 0;
  // Whether trial `index`, when not kept, is to be run now: a shard (`--shard K/N`) runs its
  // own range of the trials and leaves the others to the other shards.
  virtual bool wanted(std::size_t /*index*/) const { return true; }
};

// Runs policy on robots made by factory. Trials run in parallel; the results are identical at
// any thread count (each trial depends on its seed alone). With a store, the trials it kept are
// not run again and every trial run is handed to it as it ends; a trial's record is then in the
// store, not in the returned run. A trial neither kept nor wanted by the store is not run: its
// place in the returned run holds only its seed (a shard's run, which writes no output).
// `progress` counts kept trials as done.
EvaluationRun evaluate(const WalkPolicy& policy, const RobotFactory& factory,
                       const EvaluationSpec& spec,
                       const std::function<void(std::size_t, std::size_t)>& progress = {},
                       TrialStore* store = nullptr);

// One trial, for callers that want the controller and the robot in hand. `watch`, when given,
// sees the observation of every control cycle (the synthetic teacher's eyes).
using TrialWatch = std::function<void(const Observation&)>;
EvaluatedTrial run_evaluation_trial(CycleController& controller, ObservedRobot& robot,
                                    const EvaluationSpec& spec, std::uint64_t seed,
                                    const TrialWatch& watch = {});

FallDirection fall_direction(const Observation& at_fall);

}  // namespace gaitcoach::controller
