#include "teacher_bot/lean_trim.hpp"
#include "teacher_bot/uses.hpp"

#include <cmath>

namespace gaitcoach::teacher {

double beyond_deadband(double v, double deadband) {
  if (v > deadband) return v - deadband;
  if (v < -deadband) return v + deadband;
  return 0.0;
}

void LeanTrim::reset() {
  lean_.fill(0.0);
  reference_sum_.fill(0.0);
  reference_samples_ = 0;
}

std::optional<std::array<double, 2>> LeanTrim::update(double roll_rad, double pitch_rad,
                                                      double time_s, double dt_s, bool first) {
  const std::array<double, 2> tilt{roll_rad, pitch_rad};
  const double keep = first ? 0.0 : std::exp(-dt_s / options_.lean_s);
  for (std::size_t i = 0; i < tilt.size(); ++i) {
    lean_[i] = keep * lean_[i] + (1.0 - keep) * tilt[i];
  }
  if (time_s >= options_.reference_start_s && time_s < options_.reference_end_s) {
    reference_sum_[0] += tilt[0];
    reference_sum_[1] += tilt[1];
    ++reference_samples_;
  }
  // A teacher that watched the walk before knows its lean and trims once the robot is off the
  // start; otherwise it trims once it has taken the reference from this run.
  const bool knows_walk =
      !std::isnan(options_.reference_roll_rad) && !std::isnan(options_.reference_pitch_rad);
  const bool trims = knows_walk ? time_s >= options_.reference_start_s
                                : time_s >= options_.reference_end_s && reference_samples_ > 0;
  if (!trims) return std::nullopt;
  // An axis the watch left unknown takes this run's reference (there are samples: a teacher
  // that does not know both axes trims only once it has them).
  std::array<double, 2> reference{options_.reference_roll_rad, options_.reference_pitch_rad};
  for (std::size_t i = 0; i < reference.size(); ++i) {
    if (std::isnan(reference[i])) reference[i] = reference_sum_[i] / reference_samples_;
  }
  return std::array<double, 2>{
      beyond_deadband(lean_[0] - reference[0], options_.roll_deadband_rad),
      beyond_deadband(lean_[1] - reference[1], options_.pitch_deadband_rad)};
}

}  // namespace gaitcoach::teacher
