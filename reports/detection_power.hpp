#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "reports/stats.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// How large a drop in distance before falling the nightly comparison (compare_stability) flags,
// estimated by simulation over the statistics: both the baseline and the current sample are
// drawn with replacement from a reference sample (a real evaluation); in the current one every
// trial that fell walked `drop_cm` less (not below 0), trials that finished still finish. The
// rate of samples flagged as regressed (or mixed) is the detection rate; at drop 0 it is the
// false alarm rate. The same draws serve every drop, so the curve is smooth and reproducible.

struct PowerOptions {
  int trials = 30;  // per sample, baseline and current alike
  double alpha = 0.01;
  int repetitions = 2000;
  double target = 0.9;     // the detection rate asked for: "flagged 9 times in 10"
  double step_cm = 10.0;   // the grid of drops, refined by bisection around the target
  std::uint64_t seed = 1;  // of the resampling
};

struct PowerPoint {
  double drop_cm = 0.0;                       // what every fallen trial lost
  double median_drop_cm = 0.0;                // what the reference's median lost with it
  std::optional<double> median_drop_percent;  // of the reference's median, when it is > 0
  double detection_rate = 0.0;
};

struct PowerCurve {
  double reference_median_cm = 0.0;
  double false_alarm_rate = 0.0;   // the detection rate at drop 0
  std::vector<PowerPoint> points;  // the grid, from 0 up to the first point at the target
  // The smallest drop (to 1/32 of the grid step) flagged at the target rate; none when even
  // losing every fallen trial's whole distance is not flagged that often.
  std::optional<PowerPoint> at_target;
};

// Throws InputError for an empty or inconsistent reference sample, trials or repetitions < 1,
// alpha or target outside (0, 1), or a step that is not positive.
PowerCurve detection_power(const StabilitySample& reference, const PowerOptions& options = {});

}  // namespace gaitcoach::reports
