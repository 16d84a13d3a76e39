#include "controller/capture/capture.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "reports/results.hpp"
#include "robot/error.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

struct Segment {
  std::size_t trial;
  double begin;  // fractional row index where the cycle starts
  double end;    // and where the next one starts
};

using Records = std::vector<TrialRecord>;

double command_rad(const TrialRecord& r, Joint j) {
  return r.command ? r.command->position_rad[j] : std::numeric_limits<double>::quiet_NaN();
}

// Linear interpolation of a row's value at a fractional row.
template <typename Row, typename Value>
double sample(const std::vector<Row>& t, const Value& value, double row) {
  const double clamped = std::clamp(row, 0.0, static_cast<double>(t.size() - 1));
  const auto lo = static_cast<std::size_t>(std::floor(clamped));
  const auto hi = std::min(lo + 1, t.size() - 1);
  const double w = clamped - static_cast<double>(lo);
  return (1.0 - w) * value(t[lo]) + w * value(t[hi]);
}

double phase_or_none(const TrialRecord& r) {
  return r.phase.value_or(-1.0);
}

// Cycle boundaries where the phase wraps from near 1 back to near 0, at the fractional row
// where the phase, unwrapped, crosses a whole number.
std::vector<double> phase_boundaries(const Records& t) {
  std::vector<double> out;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double a = phase_or_none(t[i - 1]);
    const double b = phase_or_none(t[i]);
    if (a < 0 || b < 0) continue;
    if (b < a - 0.5) {  // wrapped
      const double span = (1.0 - a) + b;
      const double w = span > 0 ? (1.0 - a) / span : 0.0;
      out.push_back(static_cast<double>(i - 1) + w);
    }
  }
  return out;
}

// The rows where the engine is stepping: commands not constant. Periodicity needs no phase.
std::pair<std::size_t, std::size_t> active_range(const Records& t) {
  auto moving = [&](std::size_t i) {
    for (Joint j : paper_joints()) {
      if (std::abs(command_rad(t[i], j) - command_rad(t[i - 1], j)) > 1e-6) return true;
    }
    return false;
  };
  std::size_t first = 1, last = t.size() - 1;
  while (first < t.size() && !moving(first)) ++first;
  while (last > first && !moving(last)) --last;
  return {first, last};
}

// Period in rows from the autocorrelation of the mean-removed commands, refined to a fraction
// of a row by a parabola through the peak.
double autocorrelation_period(const Records& t, std::size_t begin, std::size_t end) {
  const auto& cols = paper_joints();
  const std::size_t n = end - begin;
  std::vector<double> mean(cols.size(), 0.0);
  for (std::size_t k = 0; k < cols.size(); ++k) {
    for (std::size_t i = begin; i < end; ++i) mean[k] += command_rad(t[i], cols[k]);
    mean[k] /= static_cast<double>(n);
  }
  auto corr = [&](std::size_t lag) {
    double s = 0.0, e0 = 0.0, e1 = 0.0;
    for (std::size_t i = begin; i + lag < end; ++i) {
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const double a = command_rad(t[i], cols[k]) - mean[k];
        const double b = command_rad(t[i + lag], cols[k]) - mean[k];
        s += a * b;
        e0 += a * a;
        e1 += b * b;
      }
    }
    return e0 > 0 && e1 > 0 ? s / std::sqrt(e0 * e1) : 0.0;
  };
  const std::size_t max_lag = n / 2;
  std::vector<double> r(max_lag + 1, 0.0);
  for (std::size_t lag = 1; lag <= max_lag; ++lag) r[lag] = corr(lag);
  // The first peak after the correlation has gone negative: the fundamental, not a harmonic
  // (a later multiple of a period that is not a whole number of rows can correlate a little
  // better, so take the first local maximum that comes close to the best one).
  std::size_t lag = 1;
  while (lag < max_lag && r[lag] > 0) ++lag;
  double top = 0.0;
  for (std::size_t l = lag; l < max_lag; ++l) top = std::max(top, r[l]);
  if (top < 0.5) return 0.0;
  std::size_t best = 0;
  for (std::size_t l = std::max<std::size_t>(lag, 1); l + 1 < max_lag; ++l) {
    if (r[l] >= 0.9 * top && r[l] >= r[l - 1] && r[l] >= r[l + 1]) {
      best = l;
      break;
    }
  }
  if (best == 0) return 0.0;
  const double y0 = r[best - 1], y1 = r[best], y2 = r[best + 1];
  const double denom = y0 - 2 * y1 + y2;
  return static_cast<double>(best) + (std::abs(denom) > 1e-12 ? 0.5 * (y0 - y2) / denom : 0.0);
}

std::vector<double> periodicity_boundaries(const Records& t, double& period_rows) {
  const auto [begin, end] = active_range(t);
  if (end <= begin + 4) return {};
  period_rows = autocorrelation_period(t, begin, end);
  if (period_rows < 4) return {};
  auto distance = [&](double a, double b) {
    double s = 0.0;
    for (Joint j : paper_joints()) {
      const auto command = [j](const TrialRecord& r) { return command_rad(r, j); };
      const double d = sample(t, command, a) - sample(t, command, b);
      s += d * d;
    }
    return s;
  };
  // Start one period in, away from the start from standing; each next boundary is where the
  // configuration comes back closest to the first boundary's, within a third of a period of
  // where the period puts it.
  std::vector<double> out{static_cast<double>(begin) + period_rows};
  while (true) {
    const double guess = out.back() + period_rows;
    if (guess + period_rows / 3 >= static_cast<double>(end)) break;
    double best = guess, best_d = 1e300;
    for (double x = guess - period_rows / 3; x <= guess + period_rows / 3; x += 0.25) {
      const double d = distance(out.front(), x);
      if (d < best_d) {
        best_d = d;
        best = x;
      }
    }
    out.push_back(best);
  }
  return out;
}

}  // namespace

CaptureResult capture_cycle(const std::vector<RecordedTrial>& trials,
                            const CaptureOptions& options) {
  if (trials.empty()) throw InputError("capture: no completed trials to capture a cycle from");
  CaptureResult result;
  std::vector<Segment> segments;
  std::vector<double> lengths;
  bool all_phase = options.use_phase;
  for (const auto& trial : trials) {
    bool any = false;
    for (const auto& r : trial.records) any = any || phase_or_none(r) >= 0;
    all_phase = all_phase && any;
  }
  result.method = all_phase ? "phase" : "periodicity";
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const Records& t = trials[i].records;
    if (t.size() < 8) throw InputError("capture: " + trials[i].name + " has too few rows");
    double period_rows = 0.0;
    const std::vector<double> bounds =
        all_phase ? phase_boundaries(t) : periodicity_boundaries(t, period_rows);
    // Phase boundaries begin with the first wrap, which ends the first cycle from standing;
    // the periodicity method already starts one period in.
    // Both therefore leave out one cycle fewer than skip_cycles here.
    const std::size_t skip = static_cast<std::size_t>(std::max(0, options.skip_cycles - 1));
    const std::size_t skip_last = static_cast<std::size_t>(std::max(0, options.skip_last_cycles));
    for (std::size_t b = skip; b + 1 + skip_last < bounds.size(); ++b) {
      segments.push_back({i, bounds[b], bounds[b + 1]});
      lengths.push_back(bounds[b + 1] - bounds[b]);
    }
  }
  if (segments.empty()) {
    throw InputError("capture: found no complete walk cycle in " + std::to_string(trials.size()) +
                     " trial(s) (" + result.method + " method)");
  }
  // Cycles far from the typical length are the start and the stop, or a stumble: leave them out.
  const double median_len = quantile(lengths, 0.5);
  std::vector<Segment> kept;
  for (const auto& s : segments) {
    if (std::abs((s.end - s.begin) - median_len) <= 0.1 * median_len) kept.push_back(s);
  }
  const int T = options.T > 0 ? options.T : static_cast<int>(std::lround(median_len));
  if (T < 4) throw InputError("capture: the cycle is shorter than 4 timesteps");
  result.cycles_averaged = static_cast<int>(kept.size());

  const Records& first = trials.front().records;
  const double dt = first.size() > 1 ? first[1].time_s - first[0].time_s : 0.02;
  result.period_s = median_len * dt;

  // Columns by trial (every recording has the same header, but do not assume its order).
  WalkCycle cycle;
  cycle.timestep_s = result.period_s / T;
  cycle.commands.assign(static_cast<std::size_t>(T), JointArray<double>{});
  SensorModel model;
  model.mean.assign(static_cast<std::size_t>(T), {});
  model.sigma.assign(static_cast<std::size_t>(T), {});
  std::vector<std::array<double, kSensorChannelCount>> sum_sq(static_cast<std::size_t>(T));
  const double n = static_cast<double>(kept.size());
  // The readings smoothed as Algorithm 1 smooths them, trial by trial from the first row.
  const bool smooth = options.smoothing_window > 1;
  std::vector<std::vector<SensorReading>> smoothed_trials;
  if (smooth) {
    for (const auto& trial : trials) {
      smoothed_trials.push_back(
          smoothed_readings(sensor_readings(trial.records), options.smoothing_window));
    }
  }
  SensorModel smoothed_model;
  smoothed_model.mean.assign(static_cast<std::size_t>(T), {});
  smoothed_model.sigma.assign(static_cast<std::size_t>(T), {});
  std::vector<std::array<double, kSensorChannelCount>> smoothed_sum_sq(static_cast<std::size_t>(T));
  JointArray<double> overall{};
  for (const auto& s : kept) {
    const Records& t = trials[s.trial].records;
    for (int k = 0; k < T; ++k) {
      const double row = s.begin + (s.end - s.begin) * k / T;
      auto& q = cycle.commands[static_cast<std::size_t>(k)];
      for (std::size_t j = 0; j < static_cast<std::size_t>(kJointCount); ++j) {
        const double v = sample(
            t, [j](const TrialRecord& r) { return command_rad(r, static_cast<Joint>(j)); }, row);
        q[j] += v / n;
        overall[j] += v / (n * T);
      }
      for (std::size_t c = 0; c < kSensorChannelCount; ++c) {
        const double v = sample(
            t, [c](const TrialRecord& r) { return r.sensors[c]; }, row);
        model.mean[static_cast<std::size_t>(k)][c] += v / n;
        sum_sq[static_cast<std::size_t>(k)][c] += v * v;
        if (smooth) {
          const double m = sample(
              smoothed_trials[s.trial], [c](const SensorReading& r) { return r[c]; }, row);
          smoothed_model.mean[static_cast<std::size_t>(k)][c] += m / n;
          smoothed_sum_sq[static_cast<std::size_t>(k)][c] += m * m;
        }
      }
    }
  }
  const auto& paper = paper_joints();
  for (auto& q : cycle.commands) {
    for (const auto& info : joint_table()) {
      if (std::find(paper.begin(), paper.end(), info.joint) == paper.end())
        q[info.joint] = overall[info.joint];
    }
    q[RHipYawPitch] = q[LHipYawPitch];
  }
  auto finish_sigma = [&](SensorModel& m,
                          const std::vector<std::array<double, kSensorChannelCount>>& sq) {
    for (int k = 0; k < T; ++k) {
      for (std::size_t c = 0; c < kSensorChannelCount; ++c) {
        const double mean = m.mean[static_cast<std::size_t>(k)][c];
        const double var =
            n > 1 ? (sq[static_cast<std::size_t>(k)][c] - n * mean * mean) / (n - 1) : 0.0;
        m.sigma[static_cast<std::size_t>(k)][c] = std::sqrt(std::max(0.0, var));
      }
    }
  };
  finish_sigma(model, sum_sq);
  result.cycle.cycle = std::move(cycle);
  result.cycle.sensors = std::move(model);
  if (smooth) {
    finish_sigma(smoothed_model, smoothed_sum_sq);
    result.cycle.smoothed =
        SmoothedSensorModel{options.smoothing_window, std::move(smoothed_model)};
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto& t : trials) names.push_back(t.name);
  result.cycle.info = {{"method", result.method},
                       {"cycles_averaged", result.cycles_averaged},
                       {"cycles_found", segments.size()},
                       {"skip_cycles", options.skip_cycles},
                       {"skip_last_cycles", options.skip_last_cycles},
                       {"period_s", result.period_s},
                       {"source_trials", names}};
  return result;
}

std::vector<RecordedTrial> load_completed_trials(const std::filesystem::path& dir,
                                                 nlohmann::json& summary,
                                                 std::vector<std::string>& skipped) {
  const auto path = dir / "summary.json";
  summary = read_json_file(path, "is " + dir.string() + " a walk recording?");
  if (!summary.contains("trials") || !summary["trials"].is_array()) {
    throw InputError(path.string() + ": has no \"trials\" array");
  }
  std::vector<RecordedTrial> out;
  for (const auto& t : summary["trials"]) {
    if (!t.is_object() || !t.contains("file") || !t["file"].is_string()) {
      throw InputError(path.string() + ": a trial without a \"file\"");
    }
    const std::string name = (dir / t["file"].get<std::string>()).string();
    const bool completed = t.value("completed", false) && !t.value("fell", true);
    if (!completed) {
      skipped.push_back(name + " (did not complete its distance)");
      continue;
    }
    out.push_back({name, read_trial_csv(name, TrialCsv::kWalk)});
  }
  return out;
}

}  // namespace gaitcoach::controller
