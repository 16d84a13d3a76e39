#include "controller/evaluation/tune.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

bool is_closed_loop(const std::string& policy) {
  return policy == "closed-loop" || policy == "closed-loop-limited" ||
         policy == "closed-loop-linear";
}

std::string joined_or_none(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

int whole(const std::string& name, double value, int min_value) {
  if (!(value >= min_value) || value != std::floor(value) || value > 1e6) {
    throw InputError("--param " + name + ": " + format_number(value) +
                     " is not a whole number of at least " + std::to_string(min_value));
  }
  return static_cast<int>(value);
}

double finite(const std::string& name, double value) {
  if (!std::isfinite(value)) {
    throw InputError("--param " + name + ": " + format_number(value) + " is not a finite number");
  }
  return value;
}

double at_least(const std::string& name, double value, double min_value, bool strictly) {
  finite(name, value);
  if (strictly ? !(value > min_value) : !(value >= min_value)) {
    throw InputError("--param " + name + ": " + format_number(value) + " must be " +
                     (strictly ? "above " : "at least ") + format_number(min_value));
  }
  return value;
}

std::string values_text(const std::vector<std::pair<std::string, double>>& values) {
  std::string s;
  for (const auto& [name, v] : values) s += (s.empty() ? "" : " ") + name + "=" + format_number(v);
  return s;
}

PolicyOptions candidate_options(const TuneSpec& spec,
                                const std::vector<std::pair<std::string, double>>& values) {
  PolicyOptions o = spec.base;
  for (const auto& [name, v] : values) set_parameter(o, spec.policy, name, v);
  return o;
}

}  // namespace

std::string to_string(TuneSearch search) {
  return search == TuneSearch::kCoordinate ? "coordinate" : "grid";
}

TuneSearch tune_search_from_string(const std::string& word) {
  if (word == "grid") return TuneSearch::kGrid;
  if (word == "coordinate") return TuneSearch::kCoordinate;
  throw InputError("--search must be grid or coordinate, not '" + word + "'");
}

const std::vector<std::string>& tunable_parameters(const std::string& policy) {
  static const std::vector<std::string> closed_loop{"K", "smoothing_window", "sigma_floor",
                                                    "correction_rate_mm_per_s", "bandwidth"};
  static const std::vector<std::string> sensor_joint{"correction_interval"};
  static const std::vector<std::string> hand_tuned{"a_roll", "b_roll_rad", "a_pitch",
                                                   "b_pitch_rad"};
  static const std::vector<std::string> none;
  if (is_closed_loop(policy)) return closed_loop;
  if (policy == "sensor-joint") return sensor_joint;
  if (policy == "hand-tuned") return hand_tuned;
  return none;
}

void set_parameter(PolicyOptions& o, const std::string& policy, const std::string& name,
                   double value) {
  const auto& allowed = tunable_parameters(policy);
  if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
    throw InputError("--param " + name + ": the policy " + policy + " has no such parameter (" +
                     (allowed.empty() ? std::string("it has none to tune")
                                      : "it has " + joined_or_none(allowed)) +
                     ")");
  }
  if (name == "K") {
    o.gate_K = at_least(name, value, 0.0, true);
  } else if (name == "smoothing_window") {
    o.smoothing_window = whole(name, value, 1);
  } else if (name == "sigma_floor") {
    o.sigma_floor = at_least(name, value, 0.0, false);
  } else if (name == "correction_rate_mm_per_s") {
    o.max_correction_rate_mm_per_s = at_least(name, value, 0.0, false);
  } else if (name == "bandwidth") {
    o.gaussian_bandwidth = at_least(name, value, 0.0, true);
  } else if (name == "correction_interval") {
    o.correction_interval = whole(name, value, 1);
  } else if (name == "a_roll") {
    o.hand_tuned.a_roll = finite(name, value);
  } else if (name == "b_roll_rad") {
    o.hand_tuned.b_roll_rad = finite(name, value);
  } else if (name == "a_pitch") {
    o.hand_tuned.a_pitch = finite(name, value);
  } else if (name == "b_pitch_rad") {
    o.hand_tuned.b_pitch_rad = finite(name, value);
  }
}

TuneParameter parse_tune_parameter(const std::string& policy, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--param '" + text + "': expected NAME=V1,V2,... (parameters of " + policy +
                     ": " + joined_or_none(tunable_parameters(policy)) + ")");
  }
  TuneParameter p;
  p.name = text.substr(0, eq);
  const std::string list = text.substr(eq + 1);
  std::stringstream in(list);
  std::string item;
  std::set<double> seen;
  PolicyOptions scratch;
  while (std::getline(in, item, ',')) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || errno == ERANGE) {
      throw InputError("--param " + p.name + ": '" + item + "' is not a number (in '" + text +
                       "')");
    }
    set_parameter(scratch, policy, p.name, v);
    if (!seen.insert(v).second) {
      throw InputError("--param " + p.name + ": the value " + item + " is given twice");
    }
    p.values.push_back(v);
  }
  if (p.values.empty() || list.empty() || list.back() == ',') {
    throw InputError("--param " + p.name + ": no values after '=' (expected " + p.name +
                     "=V1,V2,...)");
  }
  return p;
}

bool tune_better(const DistanceSummary& a, const DistanceSummary& b) {
  if (a.finished != b.finished) return a.finished > b.finished;
  return a.median_cm > b.median_cm;
}

bool seed_ranges_overlap(std::pair<std::uint64_t, std::uint64_t> a,
                         std::pair<std::uint64_t, std::uint64_t> b) {
  return a.first <= b.second && b.first <= a.second;
}

std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text,
                                                         const std::string& flag) {
  const auto bad = [&] {
    return InputError(flag + ": expected FIRST-LAST (seeds, FIRST <= LAST), got '" + text + "'");
  };
  const auto dash = text.find('-');
  const std::string a = text.substr(0, dash);
  const std::string b = dash == std::string::npos ? a : text.substr(dash + 1);
  const auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18) {
      throw bad();
    }
    return static_cast<std::uint64_t>(std::stoull(s));
  };
  const auto range = std::make_pair(number(a), number(b));
  if (range.first > range.second) throw bad();
  return range;
}

TuneResult run_tune(const CycleDirectory& cycle, const RobotFactory& factory, const TuneSpec& spec,
                    const std::function<void(const std::string&)>& log) {
  if (spec.parameters.empty()) {
    throw InputError("tune: give at least one --param NAME=V1,V2,... (parameters of " +
                     spec.policy + ": " + joined_or_none(tunable_parameters(spec.policy)) + ")");
  }
  if (spec.evaluation.trials < 1) throw InputError("tune: --trials must be at least 1");
  if (spec.search == TuneSearch::kCoordinate && spec.passes < 1) {
    throw InputError("tune: --passes must be at least 1");
  }
  std::set<std::string> names;
  for (const auto& p : spec.parameters) {
    if (!names.insert(p.name).second) {
      throw InputError("--param " + p.name + " is given twice (give all its values in one)");
    }
    if (p.values.empty()) throw InputError("--param " + p.name + ": no values");
    for (double v : p.values) {
      PolicyOptions scratch;
      set_parameter(scratch, spec.policy, p.name, v);
    }
  }
  TuneResult result;
  result.tuning_seeds = {
      spec.evaluation.seed,
      spec.evaluation.seed + static_cast<std::uint64_t>(spec.evaluation.trials) - 1};
  if (spec.evaluation_seeds && seed_ranges_overlap(result.tuning_seeds, *spec.evaluation_seeds)) {
    throw InputError("tune: the tuning seeds " + std::to_string(result.tuning_seeds.first) + "-" +
                     std::to_string(result.tuning_seeds.second) + " overlap the evaluation seeds " +
                     std::to_string(spec.evaluation_seeds->first) + "-" +
                     std::to_string(spec.evaluation_seeds->second) +
                     ": a choice must never see the trials it is judged on");
  }
  // Every candidate is built once before any trial: a value make_policy refuses costs nothing.
  {
    std::vector<std::pair<std::string, double>> values;
    for (const auto& p : spec.parameters) {
      for (double v : p.values) {
        std::vector<std::pair<std::string, double>> one;
        for (const auto& q : spec.parameters) one.emplace_back(q.name, q.values.front());
        for (auto& [n, x] : one) {
          if (n == p.name) x = v;
        }
        make_policy(spec.policy, cycle, spec.policy_dir, candidate_options(spec, one));
      }
    }
  }
  EvaluationSpec evaluation = spec.evaluation;
  evaluation.record = TrialRecording::kNone;
  std::map<std::vector<double>, std::size_t> done;
  const auto evaluate_row = [&](const std::vector<double>& x) -> std::size_t {
    if (const auto it = done.find(x); it != done.end()) return it->second;
    TuneRow row;
    for (std::size_t i = 0; i < x.size(); ++i)
      row.values.emplace_back(spec.parameters[i].name, x[i]);
    const auto policy =
        make_policy(spec.policy, cycle, spec.policy_dir, candidate_options(spec, row.values));
    TrialStore* store = spec.row_store ? spec.row_store(result.rows.size()) : nullptr;
    row.evaluation = evaluate(*policy, factory, evaluation, {}, store).evaluation;
    row.summary = summarize(row.evaluation);
    if (log) {
      std::ostringstream line;
      line << values_text(row.values) << ": median " << row.summary.median_cm << " cm, "
           << row.summary.finished << "/" << row.summary.trials << " finished";
      log(line.str());
    }
    result.rows.push_back(std::move(row));
    done[x] = result.rows.size() - 1;
    return result.rows.size() - 1;
  };
  const auto better = [&](std::size_t a, std::size_t b) {
    return tune_better(result.rows[a].summary, result.rows[b].summary);
  };

  if (spec.search == TuneSearch::kGrid) {
    std::vector<std::size_t> index(spec.parameters.size(), 0);
    while (true) {
      std::vector<double> x;
      for (std::size_t i = 0; i < index.size(); ++i)
        x.push_back(spec.parameters[i].values[index[i]]);
      const std::size_t r = evaluate_row(x);
      if (r == 0 || better(r, result.chosen)) result.chosen = r;
      // The last parameter varies fastest.
      std::size_t k = index.size();
      while (k > 0) {
        --k;
        if (++index[k] < spec.parameters[k].values.size()) break;
        index[k] = 0;
        if (k == 0) return result;
      }
    }
  }

  std::vector<double> current;
  for (const auto& p : spec.parameters) current.push_back(p.values.front());
  result.chosen = evaluate_row(current);
  for (int pass = 0; pass < spec.passes; ++pass) {
    bool changed = false;
    for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
      std::size_t best = result.chosen;
      std::vector<double> best_x = current;
      for (double v : spec.parameters[i].values) {
        std::vector<double> x = current;
        x[i] = v;
        const std::size_t r = evaluate_row(x);
        if (better(r, best)) best = r, best_x = x;
      }
      if (best != result.chosen) {
        result.chosen = best;
        current = best_x;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return result;
}

nlohmann::ordered_json to_json(const TuneResult& result, const TuneSpec& spec,
                               const nlohmann::ordered_json& extra) {
  const auto values_json = [](const std::vector<std::pair<std::string, double>>& values) {
    nlohmann::ordered_json v = nlohmann::ordered_json::object();
    for (const auto& [name, x] : values) v[name] = x;
    return v;
  };
  nlohmann::ordered_json j;
  j["tune"] = 1;
  j["policy"] = spec.policy;
  j["policy_dir"] = spec.policy_dir ? nlohmann::ordered_json(spec.policy_dir->string()) : nullptr;
  j["search"] = to_string(spec.search);
  if (spec.search == TuneSearch::kCoordinate) j["passes"] = spec.passes;
  j["objective"] = kTuneObjective;
  j["tuning_seeds"] = {result.tuning_seeds.first, result.tuning_seeds.second};
  j["trials"] = spec.evaluation.trials;
  j["course_m"] = spec.evaluation.course_m;
  nlohmann::ordered_json base = nlohmann::ordered_json::object();
  add_to_config(base, spec.base);
  j["base_options"] = base;
  j["parameters"] = nlohmann::ordered_json::array();
  for (const auto& p : spec.parameters) {
    j["parameters"].push_back({{"name", p.name}, {"values", p.values}});
  }
  j["rows"] = nlohmann::ordered_json::array();
  for (const auto& r : result.rows) {
    nlohmann::ordered_json row;
    row["values"] = values_json(r.values);
    row["distances_cm"] = nlohmann::ordered_json::array();
    for (const auto& t : r.evaluation.trials) row["distances_cm"].push_back(t.distance_cm);
    row["median_cm"] = r.summary.median_cm;
    row["q1_cm"] = r.summary.q1_cm;
    row["q3_cm"] = r.summary.q3_cm;
    row["finished"] = r.summary.finished;
    row["trials"] = r.summary.trials;
    j["rows"].push_back(row);
  }
  const TuneRow& c = result.rows.at(result.chosen);
  j["choice"] = {{"row", result.chosen},
                 {"values", values_json(c.values)},
                 {"median_cm", c.summary.median_cm},
                 {"finished", c.summary.finished}};
  for (const auto& [key, value] : extra.items()) {
    if (!j.contains(key)) j[key] = value;
  }
  return j;
}

TunedChoice read_tuned_choice(const std::filesystem::path& dir) {
  TunedChoice c;
  c.file = dir / "tune.json";
  const nlohmann::json j = read_json_file(c.file);
  const auto bad = [&](const std::string& what) {
    return InputError(c.file.string() + ": " + what + " (is it a tune.json of gaitcoach tune?)");
  };
  if (!j.is_object() || !j.contains("policy") || !j["policy"].is_string()) {
    throw bad("needs a string \"policy\"");
  }
  c.policy = j["policy"].get<std::string>();
  if (!j.contains("choice") || !j["choice"].is_object() || !j["choice"].contains("values") ||
      !j["choice"]["values"].is_object()) {
    throw bad("needs \"choice\": {\"values\": {NAME: number, ...}}");
  }
  for (const auto& [name, v] : j["choice"]["values"].items()) {
    if (!v.is_number()) throw bad("choice.values." + name + " is not a number");
    c.values.emplace_back(name, v.get<double>());
  }
  const auto& seeds = j.value("tuning_seeds", nlohmann::json());
  if (!seeds.is_array() || seeds.size() != 2 || !seeds[0].is_number_unsigned() ||
      !seeds[1].is_number_unsigned() ||
      seeds[0].get<std::uint64_t>() > seeds[1].get<std::uint64_t>()) {
    throw bad("needs \"tuning_seeds\": [first, last]");
  }
  c.tuning_seeds = {seeds[0].get<std::uint64_t>(), seeds[1].get<std::uint64_t>()};
  return c;
}

}  // namespace gaitcoach::controller
