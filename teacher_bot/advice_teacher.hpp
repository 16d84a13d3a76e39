#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "teacher_bot/seen_trial.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// A piece of advice in the RoboCup paper's language (section 2.3): the operator's name,
// "ScaleSwing" (factor f in [0, 1]), "ChangeFeetDistance" (d millimetres, > 0 wider) or
// "SetArms" (angle in radians, > 0 raises), and its value. Plain data: the controller turns it
// into the operator on the walk cycle.
struct AdviceChoice {
  std::string op;
  double value = 0.0;
  std::string reason;  // what the teacher saw that led to it, one line
};

// One round of advice: what was advised for the cycle of the moment, and what came of it.
struct AdviceRound {
  int round = 0;  // 1, 2, ...
  AdviceChoice advice;
  double median_before_m = 0.0;
  double median_after_m = 0.0;
  bool kept = false;
};

struct AdviceTeacherOptions {
  int max_rounds = 8;
  // Stop after this many rounds in a row in which the advice did not improve the walk.
  int patience = 3;
  // Torso lateral sway amplitude above which sideways falls are blamed on too much swing (the
  // ZMP engine's cycle sways about 22 mm on the simulated Nao).
  double large_sway_m = 0.03;
  // ScaleSwing's factor brings the sway back toward large_sway_m, within these bounds.
  double min_swing_factor = 0.7;
  double max_swing_factor = 0.95;
  double feet_distance_step_mm = 10.0;
  double arms_step_rad = 0.2;
  // The share of trials with a stumble from which the feet are blamed for catching.
  double stumble_share = 0.5;
};

// The phase-2 teacher: after watching a few seeded executions of the current cycle it picks an
// operator and a value from what it saw, then keeps the advice if the walk improved (the median
// distance went up) and stops when advice no longer helps. Deterministic: the same executions
// give the same advice.
//
// The rule, in order:
//   - No trial fell: nothing to correct, stop.
//   - Falls mostly sideways (left/right at least as many as forward/backward): with a median
//     lateral sway above large_sway_m the swing is too much → ScaleSwing(f),
//     f = large_sway_m / sway within [min_swing_factor, max_swing_factor]; with less sway the
//     stance is too narrow → ChangeFeetDistance(+step).
//   - Falls mostly forward/backward: if the feet caught in at least stumble_share of the trials
//     → ChangeFeetDistance(+step); otherwise the arms → SetArms(+step) for forward falls,
//     SetArms(−step) for backward ones.
// Advice that did not help is not repeated on the same cycle: the next candidate for what was
// seen is tried (the other operators, the other arms direction); when none is left, it stops.
class AdviceTeacher {
 public:
  // Throws InputError for options out of range (rounds and patience < 1, factors outside
  // (0, 1] or min above max, steps not positive, share outside [0, 1]).
  explicit AdviceTeacher(AdviceTeacherOptions options = {});

  // The execution of the cycle advice starts from.
  void start(const SeenExecution& initial);
  // Advice for the current cycle, or nothing once the teacher has stopped. Calling it again
  // before judge() returns the same advice.
  std::optional<AdviceChoice> advise();
  // The execution of the cycle with the last advice applied. Returns whether the advice is kept
  // (the advised cycle becomes the current one). Throws std::logic_error without pending advice.
  bool judge(const SeenExecution& advised);

  bool stopped() const { return stopped_; }
  const std::string& stop_reason() const { return stop_reason_; }
  int rounds() const { return static_cast<int>(history_.size()); }
  const std::vector<AdviceRound>& history() const { return history_; }
  // Median distance of the current (best kept) cycle's execution.
  double current_median_m() const;
  const AdviceTeacherOptions& options() const { return options_; }

 private:
  std::vector<AdviceChoice> candidates(const SeenExecution& seen) const;
  void stop(std::string reason);

  AdviceTeacherOptions options_;
  std::optional<SeenExecution> current_;
  std::optional<AdviceChoice> pending_;
  // (operator, sign of value) that failed on the current cycle.
  std::set<std::pair<std::string, int>> rejected_;
  std::vector<AdviceRound> history_;
  int rounds_without_gain_ = 0;
  bool stopped_ = false;
  std::string stop_reason_;
};

}  // namespace gaitcoach::teacher
