#include "reports/detection_power.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {
namespace {

struct Draws {
  std::vector<std::vector<std::size_t>> baseline;
  std::vector<std::vector<std::size_t>> current;
};

Draws draw(std::size_t population, const PowerOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, population - 1);
  Draws d;
  const auto sample = [&] {
    std::vector<std::size_t> s(static_cast<std::size_t>(options.trials));
    for (auto& i : s) i = pick(rng);
    return s;
  };
  for (int r = 0; r < options.repetitions; ++r) {
    d.baseline.push_back(sample());
    d.current.push_back(sample());
  }
  return d;
}

double lowered(const StabilitySample& s, std::size_t i, double drop_cm) {
  return s.finished[i] ? s.distances_cm[i] : std::max(0.0, s.distances_cm[i] - drop_cm);
}

StabilitySample pick(const StabilitySample& reference, const std::vector<std::size_t>& indices,
                     double drop_cm) {
  StabilitySample s;
  for (std::size_t i : indices) {
    s.distances_cm.push_back(lowered(reference, i, drop_cm));
    s.finished.push_back(reference.finished[i]);
  }
  return s;
}

PowerPoint evaluate_drop(const StabilitySample& reference, const Draws& draws, double drop_cm,
                         const PowerOptions& options) {
  PowerPoint p;
  p.drop_cm = drop_cm;
  std::vector<double> shifted;
  for (std::size_t i = 0; i < reference.distances_cm.size(); ++i) {
    shifted.push_back(lowered(reference, i, drop_cm));
  }
  const double median = quantile(reference.distances_cm, 0.5);
  p.median_drop_cm = median - quantile(shifted, 0.5);
  if (median > 0.0) p.median_drop_percent = 100.0 * p.median_drop_cm / median;
  int flagged = 0;
  for (std::size_t r = 0; r < draws.baseline.size(); ++r) {
    const StabilityComparison c =
        compare_stability(pick(reference, draws.baseline[r], 0.0),
                          pick(reference, draws.current[r], drop_cm), options.alpha);
    if (c.verdict == Verdict::kRegressed || c.verdict == Verdict::kMixed) ++flagged;
  }
  p.detection_rate = static_cast<double>(flagged) / static_cast<double>(draws.baseline.size());
  return p;
}

}  // namespace

PowerCurve detection_power(const StabilitySample& reference, const PowerOptions& options) {
  if (reference.distances_cm.empty()) {
    throw InputError("detection power: the reference sample has no trials");
  }
  if (reference.finished.size() != reference.distances_cm.size()) {
    throw InputError("detection power: the reference sample needs one finished flag per trial");
  }
  for (double d : reference.distances_cm) {
    if (!std::isfinite(d)) throw InputError("detection power: a reference distance is not finite");
  }
  if (options.trials < 1 || options.repetitions < 1) {
    throw InputError("detection power: trials and repetitions must be at least 1");
  }
  if (!(options.alpha > 0.0 && options.alpha < 1.0) ||
      !(options.target > 0.0 && options.target < 1.0)) {
    throw InputError("detection power: alpha and the target rate must lie in (0, 1)");
  }
  if (!(options.step_cm > 0.0) || !std::isfinite(options.step_cm)) {
    throw InputError("detection power: the step of drops must be a positive length");
  }

  const Draws draws = draw(reference.distances_cm.size(), options);
  PowerCurve curve;
  curve.reference_median_cm = quantile(reference.distances_cm, 0.5);
  double longest_fall_cm = 0.0;
  for (std::size_t i = 0; i < reference.distances_cm.size(); ++i) {
    if (!reference.finished[i])
      longest_fall_cm = std::max(longest_fall_cm, reference.distances_cm[i]);
  }
  // Past the longest fallen distance every fallen trial is at 0: nothing more to lose.
  for (int k = 0;; ++k) {
    const double drop = k * options.step_cm;
    const PowerPoint p = evaluate_drop(reference, draws, std::min(drop, longest_fall_cm), options);
    curve.points.push_back(p);
    if (k == 0) curve.false_alarm_rate = p.detection_rate;
    if (p.detection_rate >= options.target) break;
    if (drop >= longest_fall_cm) return curve;
  }
  if (curve.points.size() == 1) {
    curve.at_target = curve.points.front();
    return curve;
  }
  double lo = curve.points[curve.points.size() - 2].drop_cm;
  PowerPoint hi = curve.points.back();
  for (int i = 0; i < 5; ++i) {
    const double mid = 0.5 * (lo + hi.drop_cm);
    const PowerPoint p = evaluate_drop(reference, draws, mid, options);
    if (p.detection_rate >= options.target) {
      hi = p;
    } else {
      lo = mid;
    }
  }
  curve.at_target = hi;
  return curve;
}

}  // namespace gaitcoach::reports
