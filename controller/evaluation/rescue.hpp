#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/uses.hpp"
#include "robot/foot_correction.hpp"
#include "robot/kinematics.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// Which foot displacement, given how long before a fall, saves an open-loop walk? The question
// behind phase 3: a teacher (or a learned policy) can only help where a correction through the
// feet still changes the outcome, and only if it comes early enough. The probe plays the cycle
// open loop on seeded trials; for every trial that falls it replays the same seed with one
// displacement of the feet (the teacher's channel: apply_foot_correction) ramped in over ramp_s,
// held for hold_s and ramped out, starting lead_s before the fall it saw. The simulation is
// deterministic, so up to that moment every replay is the trial that fell.
struct RescueShift {
  std::string name;
  FootCorrection correction;  // mm, as the teacher's handles give it
};

// Both feet forward and back by 10, 20, 30 mm, to either side by 10 mm, and 10 mm wider.
std::vector<RescueShift> default_rescue_shifts();

struct RescueSpec {
  EvaluationSpec trials;  // seeds, course, threads, time limit; record is not used
  std::vector<double> leads_s = {3.0, 2.0, 1.0, 0.5};
  std::vector<RescueShift> shifts = default_rescue_shifts();
  double ramp_s = 0.2;
  double hold_s = 1.5;
  // A replay that walks this long past the original fall, or finishes the course, saved it.
  double saved_after_s = 30.0;
};

struct RescueTry {
  double lead_s = 0.0;
  std::string shift;
  TrialResult result;  // the replay, stopped saved_after_s past the original fall
  bool saved = false;
};

struct RescueTrial {
  TrialResult plain;             // the open-loop trial
  std::vector<RescueTry> tries;  // leads × shifts, lead by lead, when it fell; else none
};

// Throws InputError for an empty cycle, no leads or shifts, a negative lead, ramp or hold, or a
// saved_after_s that is not positive. Identical at any thread count.
std::vector<RescueTrial> probe_rescues(const WalkCycle& cycle, const NaoKinematics& kinematics,
                                       const RobotFactory& factory, const RescueSpec& spec);

// rescue.json: the spec, every trial with its tries, and per lead and shift (lead-major, in the
// spec's order) how many of the falls it saved.
nlohmann::ordered_json to_json(const std::vector<RescueTrial>& trials, const RescueSpec& spec);

}  // namespace gaitcoach::controller
