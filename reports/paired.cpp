#include "reports/paired.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {
namespace {

// log C(n, k) - n log 2: the log-probability of k under Binomial(n, 1/2).
double log_half_binomial(int n, int k) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) - n * std::log(2.0);
}

// P(X >= k), X ~ Binomial(n, 1/2), summed from the far tail inward.
double upper_tail(int n, int k) {
  double p = 0.0;
  for (int i = n; i >= k; --i) p += std::exp(log_half_binomial(n, i));
  return std::min(1.0, p);
}

std::string text_field(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

std::optional<double> number_field(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

SignTest sign_test(int higher, int n) {
  if (n < 0 || higher < 0 || higher > n) {
    throw InputError("sign test: need 0 <= higher <= n, got higher = " + std::to_string(higher) +
                     " of n = " + std::to_string(n));
  }
  SignTest t;
  t.n = n;
  t.higher = higher;
  if (n == 0) return t;
  t.p_higher = upper_tail(n, higher);
  t.p_lower = upper_tail(n, n - higher);  // P(X <= k) = P(n - X >= n - k), by symmetry
  t.p_two_sided = std::min(1.0, 2.0 * std::min(t.p_higher, t.p_lower));
  return t;
}

PairedComparison compare_paired(const std::vector<TrialResult>& baseline,
                                const std::vector<TrialResult>& candidate, double tie_cm,
                                double course_cm) {
  if (!(tie_cm >= 0.0) || !std::isfinite(tie_cm)) {
    throw InputError("paired comparison: the tie tolerance must be a finite number >= 0 cm, got " +
                     number_text(tie_cm));
  }
  if (!(course_cm > 0.0) || !std::isfinite(course_cm)) {
    throw InputError("paired comparison: the course must be a finite length > 0 cm, got " +
                     number_text(course_cm));
  }
  auto by_seed = [](const std::vector<TrialResult>& trials, const char* side) {
    std::map<std::uint64_t, const TrialResult*> m;
    for (const auto& t : trials) {
      if (!m.emplace(t.seed, &t).second) {
        throw InputError(std::string("paired comparison: the ") + side + " holds seed " +
                         std::to_string(t.seed) +
                         " twice; pool evaluations of different seeds only");
      }
    }
    return m;
  };
  const auto a = by_seed(baseline, "baseline");
  const auto b = by_seed(candidate, "candidate");

  PairedComparison c;
  c.tie_cm = tie_cm;
  std::vector<double> da;
  std::vector<double> db;
  for (const auto& [seed, ta] : a) {
    const auto it = b.find(seed);
    if (it == b.end()) {
      ++c.unmatched_baseline;
      continue;
    }
    const TrialResult& tb = *it->second;
    ++c.pairs;
    da.push_back(ta->distance_cm);
    db.push_back(tb.distance_cm);
    c.baseline_cm.push_back(ta->distance_cm);
    c.candidate_cm.push_back(tb.distance_cm);
    const double diff = tb.distance_cm - ta->distance_cm;
    if (diff >= tie_cm && diff > 0.0) {
      ++c.further;
    } else if (-diff >= tie_cm && diff < 0.0) {
      ++c.shorter;
    } else {
      ++c.tied;
    }
    const bool fa = finished_course(*ta, course_cm);
    const bool fb = finished_course(tb, course_cm);
    c.finished_baseline += fa;
    c.finished_candidate += fb;
    c.finished_only_candidate += fb && !fa;
    c.finished_only_baseline += fa && !fb;
  }
  for (const auto& [seed, tb] : b) c.unmatched_candidate += a.count(seed) == 0;
  if (c.pairs == 0) {
    throw InputError("paired comparison: no trial seed is on both sides (baseline " +
                     std::to_string(baseline.size()) + " trials, candidate " +
                     std::to_string(candidate.size()) + "); evaluate both with the same --seed");
  }
  c.median_baseline_cm = quantile(da, 0.5);
  c.median_candidate_cm = quantile(db, 0.5);
  if (c.median_baseline_cm > 0.0) c.median_ratio = c.median_candidate_cm / c.median_baseline_cm;
  c.distance = sign_test(c.further, c.further + c.shorter);
  c.finishing =
      sign_test(c.finished_only_candidate, c.finished_only_candidate + c.finished_only_baseline);
  return c;
}

BootstrapInterval bootstrap_median_difference(const PairedComparison& c, int resamples,
                                              double level, std::uint64_t seed) {
  if (resamples < 100) {
    throw InputError("bootstrap: need at least 100 resamples, got " + std::to_string(resamples));
  }
  if (!(level > 0.0 && level < 1.0)) {
    throw InputError("bootstrap: the interval's level must be in (0, 1), got " +
                     number_text(level));
  }
  const std::size_t n = c.baseline_cm.size();
  if (n == 0 || c.candidate_cm.size() != n) {
    throw InputError("bootstrap: no paired trials to resample");
  }
  BootstrapInterval b;
  b.level = level;
  b.resamples = resamples;
  b.estimate_cm = quantile(c.candidate_cm, 0.5) - quantile(c.baseline_cm, 0.5);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<double> diffs, xa(n), xb(n);
  diffs.reserve(static_cast<std::size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = pick(rng);
      xa[i] = c.baseline_cm[k];
      xb[i] = c.candidate_cm[k];
    }
    diffs.push_back(quantile(xb, 0.5) - quantile(xa, 0.5));
  }
  b.low_cm = quantile(diffs, (1.0 - level) / 2.0);
  b.high_cm = quantile(diffs, 1.0 - (1.0 - level) / 2.0);
  return b;
}

std::optional<std::string> pairing_mismatch(const std::vector<nlohmann::json>& documents,
                                            const std::vector<std::string>& names,
                                            bool across_steps) {
  if (documents.size() != names.size()) {
    throw InputError("pairing check: " + std::to_string(documents.size()) + " evaluations but " +
                     std::to_string(names.size()) + " names");
  }
  for (std::size_t i = 1; i < documents.size(); ++i) {
    const nlohmann::json& first = documents.front();
    const nlohmann::json& other = documents[i];
    const std::string pair = names.front() + " and " + names[i];
    const auto ca = number_field(first, "course_cm");
    const auto cb = number_field(other, "course_cm");
    if (ca && cb && *ca != *cb) {
      return pair + " walked different courses (" + number_text(*ca) + " and " + number_text(*cb) +
             " cm)";
    }
    const std::string ua = text_field(first, "uncertainty");
    const std::string ub = text_field(other, "uncertainty");
    if (ua != ub) {
      return pair + " ran under different uncertainty (" + (ua.empty() ? "?" : ua) + " and " +
             (ub.empty() ? "?" : ub) + "): the same seed is not the same world";
    }
    for (const char* key : {"physics_dt_s", "control_dt_s"}) {
      if (across_steps) break;
      const auto a = number_field(first, key);
      const auto b = number_field(other, key);
      if (a && b && *a != *b) {
        return pair + " differ in " + key + " (" + number_text(*a) + " and " + number_text(*b) +
               ")";
      }
    }
  }
  return std::nullopt;
}

std::string format_p(double p) {
  if (p < 0.001) return "< 0.001";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", p);
  return buf;
}

}  // namespace gaitcoach::reports
