#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "reports/uses.hpp"

namespace gaitcoach::reports {

// Plain result data, produced by the evaluation harness and read by reports and the history.
// Nothing here knows about the simulation or the controller.

enum class FallDirection { kNone, kForward, kBackward, kLeft, kRight };
std::string to_string(FallDirection d);
FallDirection fall_direction_from_string(const std::string& s);  // throws InputError

struct TrialResult {
  std::uint64_t seed = 0;
  double distance_cm = 0.0;  // torso ground-truth displacement along the course
  bool fell = false;
  double time_s = 0.0;
  FallDirection fall_direction = FallDirection::kNone;
  // Control cycles the policy ran, and how many of them it sent a corrected command in; the
  // latter is absent for a policy that never corrects (open loop).
  long control_cycles = 0;
  std::optional<long> corrected_cycles;
};

struct Evaluation {
  std::string policy;  // "open-loop", "advised", "closed-loop", "sensor-joint", "hand-tuned", ...
  std::string engine;  // the engine the cycle came from: "zmp" or "sine"
  std::string trained_on;  // engine the policy was learned on, empty for none
  std::string cycle;       // the cycle directory
  double course_cm = 1130.0;
  std::uint64_t seed = 0;
  std::string uncertainty = "default";
  std::vector<TrialResult> trials;
};

// Distance statistics of an evaluation, over all trials (finished trials count with their
// distance, the course length; `finished` counts trials that covered the course). Quartiles by
// linear interpolation between order statistics (the "type 7" definition used by R, NumPy and most
// plotting libraries).
struct DistanceSummary {
  int trials = 0;
  int finished = 0;
  double median_cm = 0.0;
  double q1_cm = 0.0;
  double q3_cm = 0.0;
  double min_cm = 0.0;
  double max_cm = 0.0;
};
DistanceSummary summarize(const Evaluation& evaluation);
// Whether a trial finished a course of `course_cm`: it covered it without falling (a trial
// stopped by its time limit, still walking, has not).
bool finished_course(const TrialResult& trial, double course_cm);
double quantile(std::vector<double> values, double q);  // throws on empty or NaN input

}  // namespace gaitcoach::reports
