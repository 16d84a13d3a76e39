#include "reports/results.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {

std::string to_string(FallDirection d) {
  switch (d) {
    case FallDirection::kNone:
      return "none";
    case FallDirection::kForward:
      return "forward";
    case FallDirection::kBackward:
      return "backward";
    case FallDirection::kLeft:
      return "left";
    case FallDirection::kRight:
      return "right";
  }
  return "none";
}

FallDirection fall_direction_from_string(const std::string& s) {
  for (auto d : {FallDirection::kNone, FallDirection::kForward, FallDirection::kBackward,
                 FallDirection::kLeft, FallDirection::kRight}) {
    if (to_string(d) == s) return d;
  }
  throw InputError("unknown fall direction '" + s +
                   "' (expected none, forward, backward, left or right)");
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) throw InputError("quantile of an empty set of values");
  for (double v : values) {
    if (!std::isfinite(v)) throw InputError("quantile of a set that holds a non-finite value");
  }
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

bool finished_course(const TrialResult& trial, double course_cm) {
  return !trial.fell && trial.distance_cm >= course_cm - 1e-6;
}

DistanceSummary summarize(const Evaluation& evaluation) {
  DistanceSummary s;
  std::vector<double> d;
  for (const auto& t : evaluation.trials) {
    d.push_back(t.distance_cm);
    if (finished_course(t, evaluation.course_cm)) ++s.finished;
  }
  s.trials = static_cast<int>(d.size());
  if (d.empty()) return s;
  s.median_cm = quantile(d, 0.5);
  s.q1_cm = quantile(d, 0.25);
  s.q3_cm = quantile(d, 0.75);
  s.min_cm = *std::min_element(d.begin(), d.end());
  s.max_cm = *std::max_element(d.begin(), d.end());
  return s;
}

}  // namespace gaitcoach::reports
