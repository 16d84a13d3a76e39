#include "reports/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {
namespace {

void check_sample(const std::vector<double>& values, const std::string& what) {
  if (values.empty()) throw InputError(what + " is empty; the test needs at least one value");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError(what + " holds a non-finite value at index " + std::to_string(i));
    }
  }
}

// Standard normal lower tail; erfc keeps the far tail accurate where 1 - erf would cancel.
double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

struct RankSum {
  double u_b = 0.0;
  double tie_term = 0.0;  // sum over groups of tied values of t^3 - t
};

// Mid-ranks over the combined sample; U of B follows from B's rank sum.
RankSum rank_sum(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<std::pair<double, bool>> all;  // value, belongs to B
  all.reserve(a.size() + b.size());
  for (double v : a) all.emplace_back(v, false);
  for (double v : b) all.emplace_back(v, true);
  std::sort(all.begin(), all.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  RankSum r;
  double rank_sum_b = 0.0;
  std::size_t i = 0;
  while (i < all.size()) {
    std::size_t j = i;
    while (j + 1 < all.size() && all[j + 1].first == all[i].first) ++j;
    const double mid_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) {
      if (all[k].second) rank_sum_b += mid_rank;
    }
    const double t = static_cast<double>(j - i + 1);
    r.tie_term += t * t * t - t;
    i = j + 1;
  }
  const double n_b = static_cast<double>(b.size());
  r.u_b = rank_sum_b - n_b * (n_b + 1.0) / 2.0;
  return r;
}

double log_choose(int n, int k) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
}

}  // namespace

std::string to_string(UTestMethod method) {
  return method == UTestMethod::kExact ? "exact" : "normal";
}

std::vector<double> mann_whitney_exact_pmf(int n_a, int n_b) {
  if (n_a < 0 || n_b < 0) {
    throw InputError("Mann-Whitney sample sizes must not be negative (got " + std::to_string(n_a) +
                     " and " + std::to_string(n_b) + ")");
  }
  // The distribution of U is the same with the sizes swapped; iterate over the smaller one.
  const int m = std::min(n_a, n_b);
  const int n = std::max(n_a, n_b);
  // count[j][u]: arrangements of i values of the first sample and j of the second with u pairs
  // in which the first-sample value is the larger. The largest of all values either belongs to
  // the first sample (it beats all j others) or to the second.
  std::vector<std::vector<double>> previous(n + 1, std::vector<double>{1.0});
  for (int i = 1; i <= m; ++i) {
    std::vector<std::vector<double>> current(n + 1);
    current[0] = {1.0};
    for (int j = 1; j <= n; ++j) {
      std::vector<double>& c = current[j];
      c.assign(static_cast<std::size_t>(i) * j + 1, 0.0);
      const std::vector<double>& largest_first = previous[j];  // size (i-1)*j + 1
      for (std::size_t u = 0; u < largest_first.size(); ++u) c[u + j] += largest_first[u];
      const std::vector<double>& largest_second = current[j - 1];  // size i*(j-1) + 1
      for (std::size_t u = 0; u < largest_second.size(); ++u) c[u] += largest_second[u];
    }
    previous = std::move(current);
  }
  std::vector<double> pmf = previous[n];
  double total = 0.0;
  for (double c : pmf) total += c;
  for (double& p : pmf) p /= total;
  return pmf;
}

MannWhitneyResult mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b) {
  check_sample(a, "Mann-Whitney sample A");
  check_sample(b, "Mann-Whitney sample B");
  const RankSum r = rank_sum(a, b);
  const bool small =
      static_cast<double>(a.size()) * static_cast<double>(b.size()) <= kMannWhitneyExactMaxPairs;
  const bool exact = small && r.tie_term == 0.0;
  return mann_whitney_u(a, b, exact ? UTestMethod::kExact : UTestMethod::kNormal);
}

MannWhitneyResult mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b,
                                 UTestMethod method) {
  check_sample(a, "Mann-Whitney sample A");
  check_sample(b, "Mann-Whitney sample B");
  const RankSum r = rank_sum(a, b);
  MannWhitneyResult result;
  result.n_a = static_cast<int>(a.size());
  result.n_b = static_cast<int>(b.size());
  result.u = r.u_b;
  result.method = method;
  result.median_a = quantile(a, 0.5);
  result.median_b = quantile(b, 0.5);
  result.median_change = result.median_b - result.median_a;
  if (result.median_a > 0.0) {
    result.median_change_percent = 100.0 * result.median_change / result.median_a;
  }

  const double n_a = result.n_a;
  const double n_b = result.n_b;
  if (method == UTestMethod::kExact) {
    if (r.tie_term != 0.0) {
      throw InputError(
          "the exact Mann-Whitney test needs samples without ties; use the normal "
          "approximation");
    }
    const std::vector<double> pmf = mann_whitney_exact_pmf(result.n_a, result.n_b);
    const auto u = static_cast<std::size_t>(std::llround(r.u_b));
    double lower = 0.0;
    for (std::size_t k = 0; k <= u; ++k) lower += pmf[k];
    double higher = 0.0;
    for (std::size_t k = u; k < pmf.size(); ++k) higher += pmf[k];
    result.p_b_lower = std::min(1.0, lower);
    result.p_b_higher = std::min(1.0, higher);
  } else {
    const double n = n_a + n_b;
    const double mean = n_a * n_b / 2.0;
    const double variance =
        n_a * n_b / 12.0 * ((n + 1.0) - (n > 1.0 ? r.tie_term / (n * (n - 1.0)) : 0.0));
    if (variance > 0.0) {
      const double sd = std::sqrt(variance);
      const double d = r.u_b - mean;
      result.z = std::copysign(std::max(0.0, std::abs(d) - 0.5), d) / sd;
      result.p_b_lower = std::min(1.0, normal_cdf((d + 0.5) / sd));
      result.p_b_higher = std::min(1.0, normal_cdf((-d + 0.5) / sd));
    }
    // With zero variance (every value tied) the samples carry no evidence: p stays 1.
  }
  result.p_two_sided = std::min(1.0, 2.0 * std::min(result.p_b_lower, result.p_b_higher));
  return result;
}

FisherResult fisher_exact(int n11, int n12, int n21, int n22) {
  if (n11 < 0 || n12 < 0 || n21 < 0 || n22 < 0) {
    throw InputError("Fisher's exact test got a negative count in the table [[" +
                     std::to_string(n11) + ", " + std::to_string(n12) + "], [" +
                     std::to_string(n21) + ", " + std::to_string(n22) + "]]");
  }
  const int n = n11 + n12 + n21 + n22;
  const int row1 = n11 + n12;
  const int col1 = n11 + n21;
  const int lo = std::max(0, row1 + col1 - n);
  const int hi = std::min(row1, col1);
  std::vector<double> log_p;
  for (int x = lo; x <= hi; ++x) {
    log_p.push_back(log_choose(col1, x) + log_choose(n - col1, row1 - x) - log_choose(n, row1));
  }
  // Normalising by the sum over the support absorbs the rounding of lgamma.
  const double max_log = *std::max_element(log_p.begin(), log_p.end());
  std::vector<double> p;
  double total = 0.0;
  for (double l : log_p) {
    p.push_back(std::exp(l - max_log));
    total += p.back();
  }
  for (double& v : p) v /= total;
  const double observed = p[static_cast<std::size_t>(n11 - lo)];
  FisherResult r;
  r.p_two_sided = 0.0;
  r.p_less = 0.0;
  r.p_greater = 0.0;
  for (int x = lo; x <= hi; ++x) {
    const double px = p[static_cast<std::size_t>(x - lo)];
    if (px <= observed * (1.0 + 1e-7)) r.p_two_sided += px;
    if (x <= n11) r.p_less += px;
    if (x >= n11) r.p_greater += px;
  }
  r.p_two_sided = std::min(1.0, r.p_two_sided);
  r.p_less = std::min(1.0, r.p_less);
  r.p_greater = std::min(1.0, r.p_greater);
  return r;
}

StabilitySample stability_sample(const Evaluation& evaluation) {
  StabilitySample s;
  for (const auto& t : evaluation.trials) {
    s.distances_cm.push_back(t.distance_cm);
    s.finished.push_back(finished_course(t, evaluation.course_cm));
  }
  return s;
}

std::string to_string(Change change) {
  switch (change) {
    case Change::kNone:
      return "~";
    case Change::kWorse:
      return "worse";
    case Change::kBetter:
      return "better";
  }
  return "~";
}

std::string to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kNoChange:
      return "~";
    case Verdict::kRegressed:
      return "regressed";
    case Verdict::kImproved:
      return "improved";
    case Verdict::kMixed:
      return "mixed";
  }
  return "~";
}

StabilityComparison compare_stability(const StabilitySample& baseline,
                                      const StabilitySample& current, double alpha) {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw InputError("the significance level alpha must lie strictly between 0 and 1 (got " +
                     std::to_string(alpha) + ")");
  }
  for (const auto* s : {&baseline, &current}) {
    const std::string name = s == &baseline ? "baseline" : "current";
    check_sample(s->distances_cm, "the " + name + " sample's distances");
    if (s->finished.size() != s->distances_cm.size()) {
      throw InputError("the " + name + " sample has " + std::to_string(s->distances_cm.size()) +
                       " distances but " + std::to_string(s->finished.size()) +
                       " finished flags; expected one flag per trial");
    }
  }
  StabilityComparison c;
  c.distance = mann_whitney_u(baseline.distances_cm, current.distances_cm);

  const auto count = [](const std::vector<bool>& flags) {
    return static_cast<int>(std::count(flags.begin(), flags.end(), true));
  };
  const int base_finished = count(baseline.finished);
  const int cur_finished = count(current.finished);
  const int base_fell = static_cast<int>(baseline.finished.size()) - base_finished;
  const int cur_fell = static_cast<int>(current.finished.size()) - cur_finished;
  c.finishes = fisher_exact(base_finished, base_fell, cur_finished, cur_fell);
  c.baseline_finish_rate = static_cast<double>(base_finished) / baseline.finished.size();
  c.current_finish_rate = static_cast<double>(cur_finished) / current.finished.size();

  if (c.distance.p_two_sided < alpha) {
    const double null_mean = c.distance.n_a * static_cast<double>(c.distance.n_b) / 2.0;
    c.distance_change = c.distance.u < null_mean ? Change::kWorse : Change::kBetter;
  }
  if (c.finishes.p_two_sided < alpha && c.current_finish_rate != c.baseline_finish_rate) {
    c.finish_change =
        c.current_finish_rate < c.baseline_finish_rate ? Change::kWorse : Change::kBetter;
  }
  const bool worse = c.distance_change == Change::kWorse || c.finish_change == Change::kWorse;
  const bool better = c.distance_change == Change::kBetter || c.finish_change == Change::kBetter;
  c.verdict = worse && better ? Verdict::kMixed
              : worse         ? Verdict::kRegressed
              : better        ? Verdict::kImproved
                              : Verdict::kNoChange;
  return c;
}

StabilityComparison compare_stability(const Evaluation& baseline, const Evaluation& current,
                                      double alpha) {
  return compare_stability(stability_sample(baseline), stability_sample(current), alpha);
}

namespace {

void check_level(double level, const char* what) {
  if (!(level > 0.0 && level < 1.0)) {
    throw InputError(std::string(what) + ": the level must be in (0, 1), got " +
                     std::to_string(level));
  }
}

// The standard normal quantile at p in (0, 1), by bisection on erfc: exact to double rounding
// and used only to build an interval, so speed does not matter.
double normal_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

Interval median_interval(std::vector<double> values, double level) {
  check_level(level, "median interval");
  if (values.empty()) throw InputError("median interval of an empty set of values");
  for (double v : values) {
    if (!std::isfinite(v))
      throw InputError("median interval of a set that holds a non-finite value");
  }
  std::sort(values.begin(), values.end());
  const int n = static_cast<int>(values.size());
  // P(X = i) for X ~ Binomial(n, 1/2), in logs so that large n does not underflow.
  const auto pmf = [n](int i) {
    return std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                    n * std::log(2.0));
  };
  const double tail = (1.0 - level) / 2.0;
  int k = 0;           // x(k), 1-based; 0 until P(X < k) <= tail holds for some k >= 1
  double below = 0.0;  // P(X < k + 1) as k grows
  for (int j = 1; j <= (n + 1) / 2; ++j) {
    below += pmf(j - 1);  // now P(X < j)
    if (below > tail) break;
    k = j;
  }
  Interval r;
  r.level = level;
  if (k == 0) {  // too few values: the whole range, which holds the median with 1 - 2 / 2^n
    r.low = values.front();
    r.high = values.back();
    r.coverage = 1.0 - 2.0 * pmf(0);
    return r;
  }
  double outside = 0.0;
  for (int i = 0; i < k; ++i) outside += pmf(i);
  r.low = values[static_cast<std::size_t>(k - 1)];
  r.high = values[static_cast<std::size_t>(n - k)];
  r.coverage = 1.0 - 2.0 * outside;
  return r;
}

Interval proportion_interval(int successes, int n, double level) {
  check_level(level, "proportion interval");
  if (n < 1 || successes < 0 || successes > n) {
    throw InputError("proportion interval: " + std::to_string(successes) + " of " +
                     std::to_string(n) + " is not a proportion");
  }
  const double z = normal_quantile(1.0 - (1.0 - level) / 2.0);
  const double p = static_cast<double>(successes) / n;
  const double z2n = z * z / n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n);
  Interval r;
  r.level = r.coverage = level;
  r.low = std::max(0.0, centre - half);
  r.high = std::min(1.0, centre + half);
  return r;
}

}  // namespace gaitcoach::reports
