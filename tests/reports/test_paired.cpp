// Paired comparison of two policies on the same seeds: the exact sign test against a brute-force
// count of outcomes, and the pairing, the ties and the refusals of compare_paired.
#include "reports/paired.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <random>

#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;

constexpr double kCourseCm = 1130.0;

TrialResult trial(std::uint64_t seed, double distance_cm, bool fell = true) {
  TrialResult t;
  t.seed = seed;
  t.distance_cm = distance_cm;
  t.fell = fell;
  return t;
}

std::string error_of(const std::vector<TrialResult>& a, const std::vector<TrialResult>& b,
                     double tie_cm = kDefaultTieCm) {
  try {
    compare_paired(a, b, tie_cm, kCourseCm);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SignTest, TailsMatchACountOfEveryOutcomeOfNFairCoins) {
  for (int n = 0; n <= 14; ++n) {
    std::vector<double> count(n + 1, 0.0);
    for (unsigned mask = 0; mask < (1u << n); ++mask) count[std::bitset<16>(mask).count()] += 1.0;
    for (int k = 0; k <= n; ++k) {
      double upper = 0.0;
      double lower = 0.0;
      for (int i = 0; i <= n; ++i) {
        if (i >= k) upper += count[i];
        if (i <= k) lower += count[i];
      }
      upper /= std::ldexp(1.0, n);
      lower /= std::ldexp(1.0, n);
      const SignTest t = sign_test(k, n);
      EXPECT_NEAR(t.p_higher, upper, 1e-12) << k << " of " << n;
      EXPECT_NEAR(t.p_lower, lower, 1e-12) << k << " of " << n;
      EXPECT_NEAR(t.p_two_sided, std::min(1.0, 2.0 * std::min(upper, lower)), 1e-12);
    }
  }
}

TEST(SignTest, NoUntiedPairsIsNoEvidenceAndBadCountsAreRefused) {
  const SignTest none = sign_test(0, 0);
  EXPECT_EQ(none.p_two_sided, 1.0);
  EXPECT_EQ(none.p_higher, 1.0);
  EXPECT_THROW(sign_test(3, 2), InputError);
  EXPECT_THROW(sign_test(-1, 2), InputError);
}

TEST(SignTest, LargeSamplesStayProbabilities) {
  const SignTest even = sign_test(500, 1000);
  EXPECT_GT(even.p_two_sided, 0.9);
  EXPECT_LE(even.p_two_sided, 1.0);
  const SignTest lopsided = sign_test(990, 1000);
  EXPECT_GT(lopsided.p_higher, 0.0);
  EXPECT_LT(lopsided.p_higher, 1e-200);
  EXPECT_NEAR(lopsided.p_lower, 1.0, 1e-12);
}

// Finishing is covering the course without falling: a trial stopped by its time limit, still
// walking (here backwards, as MuJoCo's playback of one cycle does on a few seeds), has not.
TEST(ComparePaired, ATrialStillWalkingAtItsTimeLimitHasNotFinished) {
  const std::vector<TrialResult> baseline{trial(1, 1130, false), trial(2, 1130, false),
                                          trial(3, 400, false)};
  const std::vector<TrialResult> candidate{trial(1, 1130, false), trial(2, -2080, false),
                                           trial(3, 1130, false)};
  const PairedComparison c = compare_paired(baseline, candidate, 5.0, kCourseCm);
  EXPECT_EQ(c.finished_baseline, 2);
  EXPECT_EQ(c.finished_candidate, 2);
  EXPECT_EQ(c.finished_only_baseline, 1);   // seed 2
  EXPECT_EQ(c.finished_only_candidate, 1);  // seed 3
  for (double course : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(compare_paired(baseline, candidate, 5.0, course), InputError) << course;
  }
}

TEST(ComparePaired, PairsTrialsBySeedWhateverTheirOrderAndCountsEachOutcome) {
  const std::vector<TrialResult> baseline{trial(1, 100), trial(2, 200), trial(3, 300),
                                          trial(4, 1130, false), trial(9, 50)};
  // Seed order shuffled; seed 7 has no baseline.
  const std::vector<TrialResult> candidate{trial(4, 1130, false), trial(3, 250),
                                           trial(1, 1130, false), trial(2, 203), trial(7, 10)};
  const PairedComparison c = compare_paired(baseline, candidate, 5.0, kCourseCm);
  EXPECT_EQ(c.pairs, 4);
  EXPECT_EQ(c.unmatched_baseline, 1);
  EXPECT_EQ(c.unmatched_candidate, 1);
  EXPECT_EQ(c.further, 1);  // seed 1
  EXPECT_EQ(c.shorter, 1);  // seed 3
  EXPECT_EQ(c.tied, 2);     // seed 2 (3 cm apart) and seed 4 (both finished)
  EXPECT_EQ(c.distance.n, 2);
  EXPECT_EQ(c.distance.higher, 1);
  EXPECT_EQ(c.finished_baseline, 1);
  EXPECT_EQ(c.finished_candidate, 2);
  EXPECT_EQ(c.finished_only_candidate, 1);
  EXPECT_EQ(c.finished_only_baseline, 0);
  EXPECT_EQ(c.finishing.n, 1);
  // Medians over the paired trials only: {100, 200, 300, 1130} and {1130, 203, 250, 1130}.
  EXPECT_DOUBLE_EQ(c.median_baseline_cm, 250.0);
  EXPECT_DOUBLE_EQ(c.median_candidate_cm, (250.0 + 1130.0) / 2.0);
  ASSERT_TRUE(c.median_ratio);
  EXPECT_DOUBLE_EQ(*c.median_ratio, c.median_candidate_cm / 250.0);
}

TEST(ComparePaired, APolicyThatNeverActsTiesEverywhere) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(30.0, 1130.0);
  std::vector<TrialResult> a;
  for (std::uint64_t s = 100; s < 130; ++s) a.push_back(trial(s, d(rng)));
  const PairedComparison c = compare_paired(a, a, 0.0, kCourseCm);
  EXPECT_EQ(c.pairs, 30);
  EXPECT_EQ(c.tied, 30);
  EXPECT_EQ(c.distance.p_two_sided, 1.0);
  EXPECT_EQ(c.finishing.p_two_sided, 1.0);
  EXPECT_DOUBLE_EQ(*c.median_ratio, 1.0);
}

TEST(ComparePaired, TheTieToleranceDecidesWhatCountsAsADifference) {
  const std::vector<TrialResult> a{trial(1, 100), trial(2, 100), trial(3, 100)};
  const std::vector<TrialResult> b{trial(1, 101), trial(2, 104.9), trial(3, 90)};
  const PairedComparison strict = compare_paired(a, b, 0.0, kCourseCm);
  EXPECT_EQ(strict.further, 2);
  EXPECT_EQ(strict.shorter, 1);
  const PairedComparison step = compare_paired(a, b, 5.0, kCourseCm);
  EXPECT_EQ(step.further, 0);
  EXPECT_EQ(step.shorter, 1);
  EXPECT_EQ(step.tied, 2);
}

TEST(ComparePaired, RefusesRepeatedSeedsNoCommonSeedAndABadTolerance) {
  const std::vector<TrialResult> a{trial(1, 100), trial(2, 100)};
  EXPECT_THAT(error_of({trial(1, 100), trial(1, 90)}, a), HasSubstr("seed 1 twice"));
  EXPECT_THAT(error_of(a, {trial(5, 100), trial(5, 90)}), HasSubstr("candidate holds seed 5"));
  EXPECT_THAT(error_of(a, {trial(3, 100)}), HasSubstr("no trial seed is on both sides"));
  EXPECT_THAT(error_of(a, a, -1.0), HasSubstr("tie tolerance"));
  EXPECT_THAT(error_of(a, a, std::nan("")), HasSubstr("tie tolerance"));
}

TEST(Bootstrap, TheMedianDifferenceIntervalHoldsTheEstimateAndIsReproducible) {
  std::vector<TrialResult> a, b;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(0.0, 1000.0);
  for (std::uint64_t s = 1; s <= 40; ++s) {
    const double x = d(rng);
    a.push_back(trial(s, x));
    b.push_back(trial(s, x + 50.0));  // every pair 50 cm further
  }
  const PairedComparison c = compare_paired(a, b, kDefaultTieCm, kCourseCm);
  const BootstrapInterval i = bootstrap_median_difference(c, 1000);
  EXPECT_NEAR(i.estimate_cm, 50.0, 1e-9);
  // A shift of every pair shifts every resample's medians alike.
  EXPECT_NEAR(i.low_cm, 50.0, 1e-9);
  EXPECT_NEAR(i.high_cm, 50.0, 1e-9);
  std::vector<TrialResult> noisy = b;
  for (auto& t : noisy) t.distance_cm += d(rng) - 500.0;
  const PairedComparison n = compare_paired(a, noisy, kDefaultTieCm, kCourseCm);
  const BootstrapInterval j = bootstrap_median_difference(n, 1000);
  EXPECT_LE(j.low_cm, j.estimate_cm);
  EXPECT_GE(j.high_cm, j.estimate_cm);
  EXPECT_LT(j.low_cm, j.high_cm);
  const BootstrapInterval again = bootstrap_median_difference(n, 1000);
  EXPECT_EQ(again.low_cm, j.low_cm);
  EXPECT_EQ(again.high_cm, j.high_cm);
  EXPECT_THROW(bootstrap_median_difference(n, 10), InputError);
  EXPECT_THROW(bootstrap_median_difference(n, 1000, 1.5), InputError);
}

TEST(PairingMismatch, NamesWhatDiffersBetweenWhichEvaluations) {
  const nlohmann::json a{{"course_cm", 1130.0}, {"uncertainty", "default"}};
  EXPECT_FALSE(pairing_mismatch({a, a, a}, {"a", "b", "c"}));
  nlohmann::json shorter = a;
  shorter["course_cm"] = 200.0;
  const auto course = pairing_mismatch({a, shorter}, {"runs/x", "runs/y"});
  ASSERT_TRUE(course);
  EXPECT_THAT(*course, HasSubstr("runs/x and runs/y"));
  EXPECT_THAT(*course, HasSubstr("1130 and 200 cm"));
  nlohmann::json perfect = a;
  perfect["uncertainty"] = "none";
  EXPECT_THAT(pairing_mismatch({a, perfect}, {"a", "b"}).value_or(""),
              HasSubstr("uncertainty (default and none)"));
  // Steps are compared where both record them.
  nlohmann::json fine = a;
  fine["physics_dt_s"] = 0.0005;
  EXPECT_FALSE(pairing_mismatch({a, fine}, {"a", "b"}));
  nlohmann::json coarse = a;
  coarse["physics_dt_s"] = 0.001;
  EXPECT_THAT(pairing_mismatch({fine, coarse}, {"a", "b"}).value_or(""), HasSubstr("physics_dt_s"));
  // Across steps: the same worlds at other steps pair; course and uncertainty still must match.
  EXPECT_FALSE(pairing_mismatch({fine, coarse}, {"a", "b"}, true));
  nlohmann::json coarse_perfect = coarse;
  coarse_perfect["uncertainty"] = "none";
  EXPECT_THAT(pairing_mismatch({fine, coarse_perfect}, {"a", "b"}, true).value_or(""),
              HasSubstr("uncertainty"));
  EXPECT_THROW(pairing_mismatch({a}, {"a", "b"}), InputError);
}

TEST(FormatP, SmallValuesAreBoundedNotRoundedToZero) {
  EXPECT_EQ(format_p(0.0), "< 0.001");
  EXPECT_EQ(format_p(0.0004), "< 0.001");
  EXPECT_EQ(format_p(0.0214), "0.021");
  EXPECT_EQ(format_p(1.0), "1.000");
}

}  // namespace
}  // namespace gaitcoach
