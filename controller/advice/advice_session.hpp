#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/advice/advice_operators.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"
#include "robot/observation.hpp"
#include "teacher_bot/advice_teacher.hpp"

namespace gaitcoach::controller {

// Phase 2 unattended (RoboCup paper, section 2.3): the synthetic teacher watches a few seeded
// executions of the cycle, advises, watches the advised cycle on the same seeds, keeps the
// advice when the median distance went up, and goes on until it stops (teacher_bot/
// advice_teacher.hpp gives its rule).
struct AdviseSpec {
  int trials = 5;          // executions watched per round, on seeds seed .. seed + trials - 1
  std::uint64_t seed = 1;  // the same seeds every round, so rounds differ by the advice alone
  double course_m = 11.3;
  double max_time_s = 600.0;
  int threads = 1;
  teacher::AdviceTeacherOptions teacher;
};

// What a watched execution left: the teacher's memory of each trial and, for the sensor model of
// the advised cycle, every cycle's record (EvaluationSpec::record "full").
struct WatchedExecution {
  teacher::SeenExecution seen;
  std::vector<EvaluatedTrial> trials;
};

// Plays `cycle` open loop on robots from `factory` for spec.trials seeded trials, in parallel
// (identical at any thread count), the teacher's TrialWatcher seeing every control cycle.
WatchedExecution watch_execution(const WalkCycle& cycle, const RobotFactory& factory,
                                 const AdviseSpec& spec);

struct AdviseResult {
  WalkCycle cycle;                           // the input with every kept piece of advice applied
  std::vector<Advice> kept;                  // in the order applied
  std::vector<teacher::AdviceRound> rounds;  // every round, kept or not
  std::string stop_reason;
  WatchedExecution initial;  // of the input cycle
  WatchedExecution final;    // of the advised cycle (the initial one when nothing was kept)
};

// Runs the rounds. `log` receives one line per round. Throws InputError for an empty cycle or
// spec.trials < 1.
AdviseResult advise_cycle(const WalkCycle& cycle, const NaoKinematics& kinematics,
                          const RobotFactory& factory, const AdviseSpec& spec,
                          const std::function<void(const std::string&)>& log = {});

// advice.json: the rounds (round 0 the starting cycle, then each piece of advice with its reason,
// the median before and after it, whether it was kept), the kept advice as a list that
// apply_all replays, and why the teacher stopped.
nlohmann::ordered_json to_json(const AdviseResult& result, const AdviseSpec& spec);

// μ_s(t), σ_s(t) of a cycle from the records of its playback: the readings at each cycle
// position t, from the end of the player's ramp on (the entry from standing and the growing
// swing left out) and up to `before_fall_s` before a fall (the readings of a walk losing its
// balance are not the stable walk's). With smoothing_window > 1 the model is of the readings
// smoothed as Algorithm 1 smooths them, each trial's running mean over that many control
// cycles, from when the window holds only readings after the ramp: where a closed loop starts
// to correct (CorrectionStart).
// Throws InputError when some position t has fewer than two readings.
SensorModel fit_sensor_model(const std::vector<EvaluatedTrial>& trials, int T,
                             double before_fall_s = 2.0, int smoothing_window = 1);

}  // namespace gaitcoach::controller
