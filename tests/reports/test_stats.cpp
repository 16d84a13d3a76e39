#include "reports/stats.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// P(U = u) by enumerating every way to give n_a of the ranks 1..n_a+n_b to sample A; U counts
// the pairs in which B holds the higher rank.
std::vector<double> brute_force_pmf(int n_a, int n_b) {
  const int n = n_a + n_b;
  std::vector<double> counts(static_cast<std::size_t>(n_a * n_b) + 1, 0.0);
  double total = 0.0;
  for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
    if (std::popcount(mask) != n_a) continue;
    int u = 0;
    for (int a = 0; a < n; ++a) {
      if (!(mask & (1u << a))) continue;
      for (int b = a + 1; b < n; ++b) {
        if (!(mask & (1u << b))) ++u;
      }
    }
    counts[static_cast<std::size_t>(u)] += 1.0;
    total += 1.0;
  }
  for (double& c : counts) c /= total;
  return counts;
}

std::vector<double> normal_sample(std::mt19937_64& rng, int n, double mean, double sd) {
  std::normal_distribution<double> d(mean, sd);
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(d(rng));
  return v;
}

TEST(MannWhitneyExact, ThreeByThreeMatchesTextbook) {
  const std::vector<double> pmf = mann_whitney_exact_pmf(3, 3);
  ASSERT_EQ(pmf.size(), 10u);
  // C(6,3) = 20 equally likely rank sets; U = 0 only when A holds ranks {4, 5, 6}, U = 1 only
  // for A = {3, 5, 6}, U = 2 for A = {2, 5, 6} or {3, 4, 6}.
  EXPECT_NEAR(pmf[0], 1.0 / 20.0, 1e-15);
  EXPECT_NEAR(pmf[0] + pmf[1], 2.0 / 20.0, 1e-15);
  EXPECT_NEAR(pmf[0] + pmf[1] + pmf[2], 4.0 / 20.0, 1e-15);
  EXPECT_NEAR(pmf[9], 1.0 / 20.0, 1e-15);
}

TEST(MannWhitneyExact, CumulativeProbabilitiesMatchEnumerationOfRankAssignments) {
  for (auto [n_a, n_b] : {std::pair{1, 1}, {3, 3}, {2, 7}, {4, 5}, {6, 6}, {3, 9}}) {
    SCOPED_TRACE(::testing::Message() << "n_a=" << n_a << " n_b=" << n_b);
    const std::vector<double> exact = mann_whitney_exact_pmf(n_a, n_b);
    const std::vector<double> brute = brute_force_pmf(n_a, n_b);
    ASSERT_EQ(exact.size(), brute.size());
    double cum_exact = 0.0;
    double cum_brute = 0.0;
    for (std::size_t u = 0; u < exact.size(); ++u) {
      cum_exact += exact[u];
      cum_brute += brute[u];
      EXPECT_NEAR(cum_exact, cum_brute, 1e-14) << "P(U <= " << u << ")";
    }
    EXPECT_NEAR(cum_exact, 1.0, 1e-14);
  }
}

TEST(MannWhitneyExact, SizesSwappedGiveTheSameDistribution) {
  const auto a = mann_whitney_exact_pmf(3, 8);
  const auto b = mann_whitney_exact_pmf(8, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t u = 0; u < a.size(); ++u) EXPECT_DOUBLE_EQ(a[u], b[u]);
}

TEST(MannWhitney, CompleteSeparationOfThreeAndThree) {
  const auto higher = mann_whitney_u({1, 2, 3}, {4, 5, 6});
  EXPECT_EQ(higher.method, UTestMethod::kExact);
  EXPECT_EQ(higher.u, 9.0);
  EXPECT_NEAR(higher.p_b_higher, 0.05, 1e-15);
  EXPECT_NEAR(higher.p_b_lower, 1.0, 1e-15);
  EXPECT_NEAR(higher.p_two_sided, 0.1, 1e-15);

  const auto lower = mann_whitney_u({4, 5, 6}, {1, 2, 3});
  EXPECT_EQ(lower.u, 0.0);
  EXPECT_NEAR(lower.p_b_lower, 0.05, 1e-15);
  EXPECT_NEAR(lower.p_two_sided, 0.1, 1e-15);
}

TEST(MannWhitney, ExactUpToTwentyEachWithoutTies) {
  std::mt19937_64 rng(7);
  const auto r = mann_whitney_u(normal_sample(rng, 20, 0, 1), normal_sample(rng, 20, 0, 1));
  EXPECT_EQ(r.method, UTestMethod::kExact);
  const auto big = mann_whitney_u(normal_sample(rng, 21, 0, 1), normal_sample(rng, 20, 0, 1));
  EXPECT_EQ(big.method, UTestMethod::kNormal);
}

TEST(MannWhitney, NormalApproximationCloseToExactForFifteenEach) {
  std::mt19937_64 rng(2024);
  for (double shift : {0.0, 0.5, 1.0}) {
    const auto a = normal_sample(rng, 15, 0.0, 1.0);
    const auto b = normal_sample(rng, 15, shift, 1.0);
    const auto exact = mann_whitney_u(a, b, UTestMethod::kExact);
    const auto normal = mann_whitney_u(a, b, UTestMethod::kNormal);
    EXPECT_EQ(exact.u, normal.u);
    EXPECT_NEAR(exact.p_two_sided, normal.p_two_sided, 0.01) << "shift " << shift;
    EXPECT_NEAR(exact.p_b_lower, normal.p_b_lower, 0.01) << "shift " << shift;
  }
}

TEST(MannWhitney, TiesUseTheTieCorrectedNormalApproximation) {
  // By hand: combined 1 2 2 2 3 3 3 4 with mid-ranks 1, 3, 3, 3, 6, 6, 6, 8; B = {2, 3, 3, 4} has
  // rank sum 3 + 6 + 6 + 8 = 23, so U = 23 - 4*5/2 = 13 (E[U] = 8). Two tie groups of three:
  // var = 16/12 * (9 - 2*(27 - 3)/(8*7)) = 76/7.
  const auto r = mann_whitney_u({1, 2, 2, 3}, {2, 3, 3, 4});
  EXPECT_EQ(r.method, UTestMethod::kNormal);
  EXPECT_EQ(r.u, 13.0);
  const double z = (13.0 - 8.0 - 0.5) / std::sqrt(76.0 / 7.0);
  EXPECT_NEAR(r.z, z, 1e-12);
  EXPECT_NEAR(r.p_two_sided, std::erfc(z / std::sqrt(2.0)), 1e-12);
  EXPECT_THROW(mann_whitney_u({1, 2, 2, 3}, {2, 3, 3, 4}, UTestMethod::kExact), InputError);
}

TEST(MannWhitney, IdenticalSamplesGivePOne) {
  const std::vector<double> a = {312, 450, 1130, 1130, 870, 95};
  const auto r = mann_whitney_u(a, a);
  EXPECT_EQ(r.u, 18.0);
  EXPECT_EQ(r.p_two_sided, 1.0);
  EXPECT_EQ(r.median_change, 0.0);
  const auto all_tied = mann_whitney_u({1130, 1130, 1130}, {1130, 1130});
  EXPECT_EQ(all_tied.p_two_sided, 1.0);
}

TEST(MannWhitney, MedianChangeInUnitsAndPercent) {
  const auto r = mann_whitney_u({100, 90, 110}, {80, 70, 90});
  EXPECT_DOUBLE_EQ(r.median_a, 100.0);
  EXPECT_DOUBLE_EQ(r.median_b, 80.0);
  EXPECT_DOUBLE_EQ(r.median_change, -20.0);
  ASSERT_TRUE(r.median_change_percent.has_value());
  EXPECT_DOUBLE_EQ(*r.median_change_percent, -20.0);
  EXPECT_FALSE(mann_whitney_u({-1, 0, 1}, {2, 3}).median_change_percent.has_value());
}

TEST(MannWhitney, BadInputIsAnInputError) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mann_whitney_u({1, nan, 3}, {4, 5}), InputError);
  EXPECT_THROW(mann_whitney_u({1, 2}, {std::numeric_limits<double>::infinity()}), InputError);
  EXPECT_THROW(mann_whitney_u({}, {1, 2}), InputError);
  EXPECT_THROW(mann_whitney_exact_pmf(-1, 3), InputError);
}

TEST(Fisher, LadyTastingTea) {
  // [[3, 1], [1, 3]]: X = n11 ~ Hypergeometric(8, 4, 4); P(X = 3) = 16/70, P(X = 4) = 1/70.
  const auto r = fisher_exact(3, 1, 1, 3);
  EXPECT_NEAR(r.p_greater, 17.0 / 70.0, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 34.0 / 70.0, 1e-12);
  EXPECT_NEAR(r.p_less, 69.0 / 70.0, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 0.4857, 5e-5);
  EXPECT_NEAR(r.p_greater, 0.2429, 5e-5);
}

TEST(Fisher, HandComputedHypergeometricTerms) {
  // [[1, 9], [11, 3]]: rows 10 and 14, columns 12 and 12, C(24, 10) = 1961256.
  // P(X = 0) = C(12,0) C(12,10) / C(24,10) = 66 / 1961256, P(X = 1) = 12 * 220 / 1961256.
  // The margins are symmetric, so X = 9 and X = 10 are exactly as likely as 1 and 0.
  const auto r = fisher_exact(1, 9, 11, 3);
  EXPECT_NEAR(r.p_less, 2706.0 / 1961256.0, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 5412.0 / 1961256.0, 1e-12);
  EXPECT_NEAR(r.p_greater, 1.0 - 66.0 / 1961256.0, 1e-12);
}

TEST(Fisher, EqualRowsAndEmptyTables) {
  EXPECT_NEAR(fisher_exact(7, 3, 7, 3).p_two_sided, 1.0, 1e-12);
  const auto empty = fisher_exact(0, 0, 0, 0);
  EXPECT_EQ(empty.p_two_sided, 1.0);
  EXPECT_EQ(empty.p_less, 1.0);
  EXPECT_EQ(empty.p_greater, 1.0);
  EXPECT_THROW(fisher_exact(1, -1, 2, 3), InputError);
}

StabilitySample sample(std::vector<double> distances_cm, int finished_first) {
  StabilitySample s;
  s.distances_cm = std::move(distances_cm);
  for (std::size_t i = 0; i < s.distances_cm.size(); ++i) {
    s.finished.push_back(static_cast<int>(i) < finished_first);
  }
  return s;
}

TEST(Verdict, IdenticalSamplesAreNoChange) {
  std::mt19937_64 rng(1);
  const auto s = sample(normal_sample(rng, 20, 800, 100), 6);
  const auto c = compare_stability(s, s);
  EXPECT_EQ(c.distance.p_two_sided, 1.0);
  EXPECT_NEAR(c.finishes.p_two_sided, 1.0, 1e-12);
  EXPECT_EQ(c.verdict, Verdict::kNoChange);
  EXPECT_EQ(to_string(c.verdict), "~");
}

TEST(Verdict, ClearShiftDownRegressesAndUpImproves) {
  std::mt19937_64 rng(2);
  const auto before = sample(normal_sample(rng, 20, 800, 50), 0);
  const auto after = sample(normal_sample(rng, 20, 500, 50), 0);
  const auto down = compare_stability(before, after);
  EXPECT_EQ(down.distance_change, Change::kWorse);
  EXPECT_EQ(down.finish_change, Change::kNone);
  EXPECT_EQ(to_string(down.verdict), "regressed");
  EXPECT_LT(down.distance.median_change, -200.0);
  const auto up = compare_stability(after, before);
  EXPECT_EQ(up.distance_change, Change::kBetter);
  EXPECT_EQ(to_string(up.verdict), "improved");
}

TEST(Verdict, FewerFinishesAloneRegress) {
  const std::vector<double> d(20, 1130.0);
  const auto c = compare_stability(sample(d, 20), sample(d, 8));
  EXPECT_EQ(c.distance_change, Change::kNone);
  EXPECT_EQ(c.finish_change, Change::kWorse);
  EXPECT_DOUBLE_EQ(c.baseline_finish_rate, 1.0);
  EXPECT_DOUBLE_EQ(c.current_finish_rate, 0.4);
  EXPECT_EQ(c.verdict, Verdict::kRegressed);
  EXPECT_EQ(compare_stability(sample(d, 8), sample(d, 20)).verdict, Verdict::kImproved);
}

TEST(Verdict, SmallDifferencesStayWithinNoise) {
  std::vector<double> baseline;
  std::vector<double> current;
  for (int i = 0; i < 20; ++i) {
    baseline.push_back(600.0 + 20.0 * i);
    current.push_back(590.0 + 20.0 * i);
  }
  const auto c = compare_stability(sample(baseline, 10), sample(current, 9));
  EXPECT_GT(c.distance.p_two_sided, 0.5);
  EXPECT_GT(c.finishes.p_two_sided, 0.5);
  EXPECT_EQ(c.verdict, Verdict::kNoChange);
}

TEST(Verdict, TestsDisagreeingInDirectionIsMixed) {
  // The baseline nearly always walks almost to the end and falls there; the current build
  // finishes more often but, when it falls, falls at the start.
  std::vector<double> baseline(50, 0.0);
  for (int i = 0; i < 50; ++i) baseline[i] = i < 2 ? 1130.0 : 1100.0 + 0.5 * i;
  std::vector<double> current(50, 0.0);
  for (int i = 0; i < 50; ++i) current[i] = i < 16 ? 1130.0 : 10.0 + i;
  const auto c = compare_stability(sample(baseline, 2), sample(current, 16));
  EXPECT_EQ(c.distance_change, Change::kWorse);
  EXPECT_EQ(c.finish_change, Change::kBetter);
  EXPECT_EQ(to_string(c.verdict), "mixed");
}

TEST(Verdict, EvaluationsAreComparedByDistanceAndFalls) {
  Evaluation before;
  Evaluation after;
  for (int i = 0; i < 12; ++i) {
    before.trials.push_back({.seed = std::uint64_t(i),
                             .distance_cm = 1130.0,
                             .fell = false,
                             .time_s = 120.0,
                             .fall_direction = FallDirection::kNone,
                             .control_cycles = 0,
                             .corrected_cycles = std::nullopt});
    after.trials.push_back({.seed = std::uint64_t(i),
                            .distance_cm = 100.0 + i,
                            .fell = true,
                            .time_s = 10.0,
                            .fall_direction = FallDirection::kForward,
                            .control_cycles = 0,
                            .corrected_cycles = std::nullopt});
  }
  const auto c = compare_stability(before, after);
  EXPECT_EQ(c.distance_change, Change::kWorse);
  EXPECT_EQ(c.finish_change, Change::kWorse);
  EXPECT_EQ(c.verdict, Verdict::kRegressed);
}

TEST(Verdict, BadInputIsAnInputError) {
  const auto ok = sample({1, 2, 3}, 1);
  auto nan = ok;
  nan.distances_cm[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(compare_stability(ok, nan), InputError);
  auto short_flags = ok;
  short_flags.finished.pop_back();
  EXPECT_THROW(compare_stability(short_flags, ok), InputError);
  EXPECT_THROW(compare_stability(ok, sample({}, 0)), InputError);
  EXPECT_THROW(compare_stability(ok, ok, 0.0), InputError);
  EXPECT_THROW(compare_stability(ok, ok, std::numeric_limits<double>::quiet_NaN()), InputError);
}

// The order statistics of the textbook tables (e.g. Conover, Practical Nonparametric Statistics,
// table A3): n = 100 gives x(40) to x(61), n = 10 gives x(2) to x(9).
TEST(MedianInterval, OrderStatisticsOfTheBinomialTables) {
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);  // unsorted: the interval sorts
  const reports::Interval h = reports::median_interval(hundred);
  EXPECT_EQ(h.low, 40.0);
  EXPECT_EQ(h.high, 61.0);
  EXPECT_NEAR(h.coverage, 0.9648, 1e-4);
  const reports::Interval t = reports::median_interval({5, 1, 9, 3, 7, 2, 8, 10, 4, 6});
  EXPECT_EQ(t.low, 2.0);
  EXPECT_EQ(t.high, 9.0);
  EXPECT_NEAR(t.coverage, 1.0 - 2.0 * 11.0 / 1024.0, 1e-12);
  // Five values cannot reach 95 %: the whole range, at the coverage it has.
  const reports::Interval f = reports::median_interval({3, 1, 2, 5, 4});
  EXPECT_EQ(f.low, 1.0);
  EXPECT_EQ(f.high, 5.0);
  EXPECT_NEAR(f.coverage, 1.0 - 2.0 / 32.0, 1e-12);
  EXPECT_LT(f.coverage, f.level);
}

// Over many samples of a continuous distribution, the interval holds the true median about as
// often as its coverage says (binomial spread of 4000 samples: about 0.003).
TEST(MedianInterval, HoldsTheTrueMedianAsOftenAsItsCoverageSays) {
  std::mt19937_64 rng(7);
  for (int n : {12, 30, 100}) {
    int held = 0;
    double coverage = 0.0;
    const int samples = 4000;
    for (int i = 0; i < samples; ++i) {
      const reports::Interval r = reports::median_interval(normal_sample(rng, n, 3.0, 2.0));
      held += r.low <= 3.0 && 3.0 <= r.high ? 1 : 0;
      coverage = r.coverage;
    }
    EXPECT_GE(coverage, 0.95) << n;
    EXPECT_NEAR(static_cast<double>(held) / samples, coverage, 0.015) << n;
  }
}

TEST(MedianInterval, BadInputIsAnInputError) {
  EXPECT_THROW(reports::median_interval({}), InputError);
  EXPECT_THROW(reports::median_interval({1.0, std::nan("")}), InputError);
  EXPECT_THROW(reports::median_interval({1.0, 2.0}, 1.0), InputError);
  EXPECT_THROW(reports::median_interval({1.0, 2.0}, 0.0), InputError);
}

// Wilson's interval against its closed form worked by hand: 5 of 10 at 95 % is 0.2366 to
// 0.7634; none of 10 is 0 to 0.2775, all of 10 its mirror image.
TEST(ProportionInterval, WilsonScoreInterval) {
  const reports::Interval half = reports::proportion_interval(5, 10);
  EXPECT_NEAR(half.low, 0.2366, 1e-4);
  EXPECT_NEAR(half.high, 0.7634, 1e-4);
  const reports::Interval none = reports::proportion_interval(0, 10);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.2775, 1e-4);
  const reports::Interval all = reports::proportion_interval(10, 10);
  EXPECT_NEAR(all.low, 1.0 - none.high, 1e-12);
  EXPECT_EQ(all.high, 1.0);
  // More trials, a narrower interval about the same share.
  const reports::Interval many = reports::proportion_interval(50, 100);
  EXPECT_LT(many.high - many.low, half.high - half.low);
  EXPECT_THROW(reports::proportion_interval(11, 10), InputError);
  EXPECT_THROW(reports::proportion_interval(-1, 10), InputError);
  EXPECT_THROW(reports::proportion_interval(0, 0), InputError);
  EXPECT_THROW(reports::proportion_interval(1, 2, 1.5), InputError);
}

}  // namespace
}  // namespace gaitcoach
