#include "reports/evaluation_io.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::reports {

nlohmann::ordered_json trial_to_json(const TrialResult& t) {
  nlohmann::ordered_json trial{{"seed", t.seed},
                               {"distance_cm", t.distance_cm},
                               {"fell", t.fell},
                               {"time_s", t.time_s},
                               {"fall_direction", to_string(t.fall_direction)}};
  if (t.control_cycles > 0) trial["control_cycles"] = t.control_cycles;
  if (t.corrected_cycles) trial["corrected_cycles"] = *t.corrected_cycles;
  return trial;
}

nlohmann::ordered_json evaluation_to_json(const Evaluation& e, const nlohmann::json& extra) {
  nlohmann::ordered_json j;
  j["policy"] = e.policy;
  j["engine"] = e.engine;
  j["trained_on"] =
      e.trained_on.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(e.trained_on);
  j["cycle"] = e.cycle;
  j["course_cm"] = e.course_cm;
  j["seed"] = e.seed;
  j["uncertainty"] = e.uncertainty;
  j["trials"] = nlohmann::ordered_json::array();
  for (const auto& t : e.trials) j["trials"].push_back(trial_to_json(t));
  if (!e.trials.empty()) {
    const DistanceSummary s = summarize(e);
    j["median_cm"] = s.median_cm;
    j["q1_cm"] = s.q1_cm;
    j["q3_cm"] = s.q3_cm;
    j["min_cm"] = s.min_cm;
    j["max_cm"] = s.max_cm;
    j["finished"] = s.finished;
  }
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

Evaluation evaluation_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source + ": not a JSON object");
  Evaluation e;
  e.policy = json_field<std::string>(j, "policy", source);
  e.engine = j.contains("engine") && j["engine"].is_string() ? j["engine"].get<std::string>() : "";
  e.trained_on = j.contains("trained_on") && j["trained_on"].is_string()
                     ? j["trained_on"].get<std::string>()
                     : "";
  e.cycle = j.contains("cycle") && j["cycle"].is_string() ? j["cycle"].get<std::string>() : "";
  e.course_cm = json_field<double>(j, "course_cm", source);
  // A course of at most a kilometre (1e999 parses as infinity).
  if (!(e.course_cm > 0.0 && e.course_cm <= 1.0e5)) {
    throw InputError(source + ": course_cm = " + j["course_cm"].dump() +
                     " is not a course length (more than 0, at most 100000 cm)");
  }
  e.seed = j.contains("seed") ? json_field<std::uint64_t>(j, "seed", source) : 0;
  e.uncertainty = j.contains("uncertainty") && j["uncertainty"].is_string()
                      ? j["uncertainty"].get<std::string>()
                      : "";
  if (!j.contains("trials") || !j["trials"].is_array()) {
    throw InputError(source + ": missing \"trials\" array");
  }
  int index = 0;
  for (const auto& t : j["trials"]) {
    const std::string where = source + ": trial " + std::to_string(index++);
    TrialResult r;
    r.seed = json_field<std::uint64_t>(t, "seed", where);
    if (!t.contains("distance_cm") || !t["distance_cm"].is_number()) {
      throw InputError(where + ": distance_cm is missing or not a number (NaN is written as null)");
    }
    r.distance_cm = t["distance_cm"].get<double>();
    if (!std::isfinite(r.distance_cm)) throw InputError(where + ": distance_cm is not finite");
    // A trial ends at the course's end or in a fall, which moves the torso by less than a metre.
    if (r.distance_cm > e.course_cm + 100.0) {
      throw InputError(where + ": distance_cm = " + t["distance_cm"].dump() +
                       " is beyond the course of " + j["course_cm"].dump() + " cm");
    }
    r.fell = json_field<bool>(t, "fell", where);
    r.time_s = json_field<double>(t, "time_s", where);
    if (!(r.time_s >= 0.0 && std::isfinite(r.time_s))) {
      throw InputError(where + ": time_s = " + t["time_s"].dump() + " is not a time (>= 0)");
    }
    // Backwards no course ends a trial: a walk that drifts back can go on for its whole time
    // limit (seen on MuJoCo: -20.8 m in 600 s). A Nao walks at well under 1 m/s, so farther back
    // than that in the trial's time, plus the metre of a fall, is no measurement.
    if (r.distance_cm < -(100.0 * r.time_s + 100.0)) {
      throw InputError(where + ": distance_cm = " + t["distance_cm"].dump() +
                       " is farther back than a walk of 1 m/s goes in its " + t["time_s"].dump() +
                       " s");
    }
    r.fall_direction =
        fall_direction_from_string(json_field<std::string>(t, "fall_direction", where));
    // Absent from older files and for policies that never correct.
    if (t.contains("control_cycles"))
      r.control_cycles = json_field<long>(t, "control_cycles", where);
    if (t.contains("corrected_cycles")) {
      r.corrected_cycles = json_field<long>(t, "corrected_cycles", where);
      if (*r.corrected_cycles < 0 || *r.corrected_cycles > r.control_cycles) {
        throw InputError(where + ": corrected_cycles must lie between 0 and control_cycles");
      }
    }
    e.trials.push_back(r);
  }
  return e;
}

void write_evaluation(const std::filesystem::path& dir, const Evaluation& e,
                      const nlohmann::json& extra) {
  std::filesystem::create_directories(dir);
  CsvTable table;
  table.columns = {"seed", "distance_cm", "fell", "time_s", "fall_direction"};
  for (const auto& t : e.trials) {
    table.rows.push_back({static_cast<double>(t.seed), t.distance_cm, t.fell ? 1.0 : 0.0, t.time_s,
                          static_cast<double>(static_cast<int>(t.fall_direction))});
  }
  // trials.csv is numeric; fall_direction codes: 0 none, 1 forward, 2 backward, 3 left, 4 right.
  write_csv(dir / "trials.csv", table);
  write_file_atomic(dir / "evaluation.json", evaluation_to_json(e, extra).dump(2) + "\n");
}

std::filesystem::path evaluation_json_path(const std::filesystem::path& dir) {
  std::error_code ignored;
  return std::filesystem::is_directory(dir, ignored) ? dir / "evaluation.json" : dir;
}

nlohmann::json read_evaluation_json(const std::filesystem::path& dir) {
  return read_json_file(evaluation_json_path(dir), "not an evaluation directory?");
}

Evaluation read_evaluation(const std::filesystem::path& dir) {
  return evaluation_from_json(read_evaluation_json(dir), evaluation_json_path(dir).string());
}

}  // namespace gaitcoach::reports
