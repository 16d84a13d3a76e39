#pragma once

#include <array>
#include <limits>
#include <optional>

#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// The slow part of the synthetic teacher's rule, "keep it upright", whichever interface it
// corrects through: the torso's tilt averaged over about lean_s (a walk cycle or so, which
// averages the sway of the steps out), judged against how the walk looks when it goes well.
// That reference is what the teacher saw while watching the walk before (reference_roll_rad,
// _pitch_rad), or, for an axis it does not know (NaN), the mean tilt from reference_start_s to
// reference_end_s of each run. The teacher trims from reference_start_s when it knows the walk
// on both axes, from reference_end_s otherwise.
struct LeanTrimOptions {
  double lean_s = 1.0;
  double roll_deadband_rad = 0.0;
  double pitch_deadband_rad = 0.0;
  double reference_start_s = 2.0;
  double reference_end_s = 6.0;
  double reference_roll_rad = std::numeric_limits<double>::quiet_NaN();
  double reference_pitch_rad = std::numeric_limits<double>::quiet_NaN();
};

class LeanTrim {
 public:
  explicit LeanTrim(LeanTrimOptions options) : options_(options) {}

  // A new run.
  void reset();
  // Sees the torso's roll and pitch at time_s (the run's clock), dt_s after the last call
  // (first: the run's first call). Returns the lean's distance from the reference beyond the
  // deadbands, {roll, pitch} in radians, once the teacher trims; nothing before.
  std::optional<std::array<double, 2>> update(double roll_rad, double pitch_rad, double time_s,
                                              double dt_s, bool first);

 private:
  LeanTrimOptions options_;
  std::array<double, 2> lean_{};
  std::array<double, 2> reference_sum_{};
  int reference_samples_ = 0;
};

// v moved toward zero by the deadband (zero inside it).
double beyond_deadband(double v, double deadband);

}  // namespace gaitcoach::teacher
