#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/results.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// Paired comparison of two policies evaluated with the same trial seeds. A trial's seed fixes
// its world (the uncertainty sample: friction, masses, latencies, the noise streams), so the
// same seed under two policies is one robot on one floor walked twice, and the difference of
// the two distances is the policy's doing, free of the seed-to-seed spread that swamps ten-trial
// medians. A policy that never acts on a seed walks it exactly as the baseline did.

// The exact sign test: under the null hypothesis each of n untied pairs favours either side
// with probability 1/2. `higher` pairs favour the candidate; n - higher the baseline.
struct SignTest {
  int n = 0;
  int higher = 0;
  double p_two_sided = 1.0;  // min(1, 2 * min(p_higher, p_lower)); 1 for n = 0
  double p_higher = 1.0;     // one-sided P(X >= higher), X ~ Binomial(n, 1/2)
  double p_lower = 1.0;      // one-sided P(X <= higher)
};
// Throws InputError unless 0 <= higher <= n.
SignTest sign_test(int higher, int n);

// Trials closer than this count as tied: one step of the Nao at the engines' 0.1 m/s. A fall
// only put off by a late correction lands within a few centimetres of where it fell before.
inline constexpr double kDefaultTieCm = 5.0;

struct PairedComparison {
  int pairs = 0;               // trials whose seed both sides hold
  int unmatched_baseline = 0;  // seeds only the baseline holds
  int unmatched_candidate = 0;
  // On the paired trials only:
  double median_baseline_cm = 0.0;
  double median_candidate_cm = 0.0;
  std::optional<double> median_ratio;  // candidate / baseline, when the baseline's median > 0
  int further = 0;  // the candidate walked further than the baseline by at least tie_cm
  int shorter = 0;
  int tied = 0;
  SignTest distance;  // over the further and shorter pairs: "further" is the candidate's side
  int finished_baseline = 0;
  int finished_candidate = 0;
  int finished_only_candidate = 0;  // McNemar's discordant pairs
  int finished_only_baseline = 0;
  SignTest finishing;  // exact McNemar test: the sign test over the discordant pairs
  double tie_cm = kDefaultTieCm;
  // The paired distances, in seed order.
  std::vector<double> baseline_cm;
  std::vector<double> candidate_cm;
};

// Pairs the trials of `baseline` and `candidate` by seed (each side may pool several
// evaluations) on a course of `course_cm`, which both must share (pairing_mismatch): a trial
// finished when it covered the course without falling, not when it merely did not fall (a trial
// still walking, or walking backwards, at its time limit). Throws InputError when a side repeats
// a seed (naming it), when tie_cm is negative or not finite, when course_cm is not positive and
// finite, or when no seed is on both sides.
PairedComparison compare_paired(const std::vector<TrialResult>& baseline,
                                const std::vector<TrialResult>& candidate, double tie_cm,
                                double course_cm);

// A percentile bootstrap interval of median(candidate) - median(baseline) over the pairs of
// `c`: the pairs resampled with replacement (both sides of a pair together, so that the
// seed-to-seed spread the pairing removes stays removed), `resamples` times, from a generator
// seeded with `seed`, so the interval is the same on every run. Throws InputError for fewer than
// 100 resamples or a level outside (0, 1).
struct BootstrapInterval {
  double estimate_cm = 0.0;  // the difference of the medians over all the pairs
  double low_cm = 0.0;
  double high_cm = 0.0;
  double level = 0.95;
  int resamples = 0;
};
BootstrapInterval bootstrap_median_difference(const PairedComparison& c, int resamples,
                                              double level = 0.95, std::uint64_t seed = 1);

// Why evaluations cannot be paired by seed, or nullopt when they can: they must share the
// course length, the uncertainty and, where their evaluation.json records them and
// `across_steps` is false, the physics and control steps. `documents` are the evaluation.json
// contents, `names` name each in the message (its directory). `across_steps` pairs the same
// worlds simulated with other steps (a seed draws the same world at any step): a comparison of
// simulator settings, not of policies.
std::optional<std::string> pairing_mismatch(const std::vector<nlohmann::json>& documents,
                                            const std::vector<std::string>& names,
                                            bool across_steps = false);

// "0.024", "< 0.001": a p-value as the report and the command print it.
std::string format_p(double p);

}  // namespace gaitcoach::reports
