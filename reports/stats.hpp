#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reports/results.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// Statistics behind the nightly stability regression: did the distances before falling, or the
// share of trials that finish the course, change between a baseline and the current build beyond
// what seed-to-seed noise explains? Everything here throws InputError on empty or non-finite
// input.

// ---- Mann–Whitney U (Wilcoxon rank-sum), two samples A (baseline) and B (current) ----

enum class UTestMethod {
  kExact,   // the exact null distribution of U; only without ties
  kNormal,  // normal approximation, tie-corrected variance, continuity correction of 0.5
};
std::string to_string(UTestMethod method);  // "exact" or "normal"

// The exact method is used automatically when the combined sample holds no ties and
// n_a * n_b <= this bound (which covers every pair of samples of up to 20 each).
inline constexpr int kMannWhitneyExactMaxPairs = 400;

struct MannWhitneyResult {
  // U of B: the number of pairs (a, b) with b > a, a tied pair counting one half. Small U means B
  // tends lower than A; U_A = n_a * n_b - u. Under the null hypothesis E[U] = n_a * n_b / 2.
  double u = 0.0;
  double p_two_sided = 1.0;  // min(1, 2 * min(p_b_lower, p_b_higher))
  double p_b_lower = 1.0;    // one-sided: P(U <= u), alternative "B tends lower than A"
  double p_b_higher = 1.0;   // one-sided: P(U >= u), alternative "B tends higher than A"
  UTestMethod method = UTestMethod::kExact;
  double z = 0.0;  // continuity-corrected standard score of u (kNormal only, 0 for kExact)
  int n_a = 0;
  int n_b = 0;
  // Median change in the data's units (median of B minus median of A, medians as in
  // gaitcoach::quantile), and as percent of A's median when that median is > 0.
  double median_a = 0.0;
  double median_b = 0.0;
  double median_change = 0.0;
  std::optional<double> median_change_percent;
};

// Chooses the method as described at kMannWhitneyExactMaxPairs.
MannWhitneyResult mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b);
// Forces a method; kExact on samples with ties throws InputError.
MannWhitneyResult mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b,
                                 UTestMethod method);

// Exact null distribution of U for sample sizes n_a, n_b >= 0 (every assignment of the ranks
// 1..n_a+n_b to the two samples equally likely): element u is P(U = u), u = 0 .. n_a * n_b.
// Computed by the recurrence over the largest observation, no tables.
std::vector<double> mann_whitney_exact_pmf(int n_a, int n_b);

// ---- Fisher's exact test on a 2x2 table [[n11, n12], [n21, n22]] ----
// With the margins fixed, X = n11 is hypergeometric. For the stability regression the rows are
// baseline and current and the columns finished and fell.
struct FisherResult {
  // Sum of the probabilities of all tables no more likely than the observed one (relative
  // tolerance 1e-7, so that tables equally likely up to rounding count).
  double p_two_sided = 1.0;
  double p_less = 1.0;     // P(X <= n11): alternative odds ratio (n11 n22)/(n12 n21) < 1
  double p_greater = 1.0;  // P(X >= n11): alternative odds ratio > 1
};
FisherResult fisher_exact(int n11, int n12, int n21, int n22);  // throws on a negative count

// ---- Verdict ----

struct StabilitySample {
  std::vector<double> distances_cm;
  std::vector<bool> finished;  // one flag per distance
};
StabilitySample stability_sample(const Evaluation& evaluation);  // finished_course

enum class Change { kNone, kWorse, kBetter };
std::string to_string(Change change);  // "~", "worse", "better"

enum class Verdict {
  kNoChange,   // "~": neither test significant
  kRegressed,  // at least one test significantly worse, none significantly better
  kImproved,   // at least one test significantly better, none significantly worse
  kMixed,      // one test significantly worse and the other significantly better
};
std::string to_string(Verdict verdict);  // "~", "regressed", "improved", "mixed"

struct StabilityComparison {
  MannWhitneyResult distance;  // A = baseline, B = current distances
  FisherResult finishes;       // [[baseline finished, fell], [current finished, fell]]
  double baseline_finish_rate = 0.0;
  double current_finish_rate = 0.0;
  // A test counts as significant when its two-sided p-value is < alpha; its direction is then
  // the sign of the effect: U below its null mean / a lower finish rate is kWorse.
  Change distance_change = Change::kNone;
  Change finish_change = Change::kNone;
  Verdict verdict = Verdict::kNoChange;
};

// alpha must lie in (0, 1); both samples need at least one trial and one flag per distance.
StabilityComparison compare_stability(const StabilitySample& baseline,
                                      const StabilitySample& current, double alpha = 0.01);
StabilityComparison compare_stability(const Evaluation& baseline, const Evaluation& current,
                                      double alpha = 0.01);

// ---- Intervals of one policy's results ----

struct Interval {
  double low = 0.0;
  double high = 0.0;
  double level = 0.95;     // the level asked for
  double coverage = 0.95;  // what the interval holds: at least `level` where the sample allows
};

// A distribution-free interval for the median: the order statistics x(k) and x(n+1-k), with k
// the largest for which P(Binomial(n, 1/2) < k) <= (1 - level) / 2, so that the interval holds
// the median with probability `coverage` >= level (n = 100, 95 %: x(40) to x(61)). Below six
// values no k reaches 95 %: the interval is then the minimum to the maximum, with the coverage
// that has. Throws InputError for no values, a non-finite one, or a level outside (0, 1).
Interval median_interval(std::vector<double> values, double level = 0.95);

// The Wilson score interval of a proportion of `successes` in `n` trials (5 of 10 at 95 %:
// 0.237 to 0.763): unlike the normal approximation, it stays within [0, 1] and is not empty at 0
// or n successes. Throws InputError unless 0 <= successes <= n, n >= 1, and 0 < level < 1.
Interval proportion_interval(int successes, int n, double level = 0.95);

}  // namespace gaitcoach::reports
