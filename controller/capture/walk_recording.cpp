#include "controller/capture/walk_recording.hpp"

#include <cstdio>

#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {

namespace {

std::string entry_name(std::size_t index) {
  const std::string name = trial_csv_name(index);
  return name.substr(0, name.size() - 4);  // without ".csv"
}

// The outcome's numbers, each in exact form, by name.
constexpr std::pair<const char*, double WalkTrialOutcome::*> kNumbers[] = {
    {"distance_m", &WalkTrialOutcome::distance_m},
    {"duration_s", &WalkTrialOutcome::duration_s},
    {"walking_time_s", &WalkTrialOutcome::walking_time_s},
    {"mean_speed_mps", &WalkTrialOutcome::mean_speed_mps},
    {"lateral_drift_m", &WalkTrialOutcome::lateral_drift_m},
    {"median_foot_slip_mm", &WalkTrialOutcome::median_foot_slip_mm},
    {"p95_foot_slip_mm", &WalkTrialOutcome::p95_foot_slip_mm},
    {"torso_height_range_m", &WalkTrialOutcome::torso_height_range_m}};

nlohmann::ordered_json write_summary(const std::filesystem::path& dir, const WalkTrialSpec& spec,
                                     std::uint64_t seed,
                                     const std::vector<WalkTrialOutcome>& outcomes,
                                     const nlohmann::json& extra, bool write_trials);

}  // namespace

std::optional<WalkTrialOutcome> JournalWalkStore::kept(std::size_t index) const {
  const std::string name = prefix_ + entry_name(index);
  const std::optional<nlohmann::json> j = journal_.entry(name);
  if (!j) return std::nullopt;
  const std::string where = journal_.file(name + ".json").string();
  if (!j->is_object()) throw InputError(where + ": not a JSON object");
  WalkTrialOutcome o;
  o.seed = json_field<std::uint64_t>(*j, "seed", where);
  o.fell = json_field<bool>(*j, "fell", where);
  o.completed = json_field<bool>(*j, "completed", where);
  o.single_support_phases = json_field<int>(*j, "single_support_phases", where);
  o.recorded = json_field<bool>(*j, "recorded", where);
  for (const auto& [key, member] : kNumbers) {
    o.*member = exact_double(json_field<nlohmann::json>(*j, key, where), where);
  }
  std::error_code ec;
  if (o.recorded && !std::filesystem::exists(dir_ / trial_csv_name(index), ec)) {
    throw InputError(where + ": its record " + (dir_ / trial_csv_name(index)).string() +
                     " is missing");
  }
  ++kept_count_;
  return o;
}

void JournalWalkStore::keep(std::size_t index, const WalkTrialOutcome& o) {
  if (o.recorded) write_trial_csv(dir_ / trial_csv_name(index), o.record, TrialCsv::kWalk);
  nlohmann::json j = {{"seed", o.seed},
                      {"fell", o.fell},
                      {"completed", o.completed},
                      {"single_support_phases", o.single_support_phases},
                      {"recorded", o.recorded}};
  for (const auto& [key, member] : kNumbers) j[key] = exact_json(o.*member);
  journal_.keep(prefix_ + entry_name(index), j);
}

nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra) {
  return write_summary(dir, spec, seed, outcomes, extra, true);
}

nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra, RunJournal& journal) {
  nlohmann::ordered_json summary = write_summary(dir, spec, seed, outcomes, extra, false);
  journal.finish(nlohmann::json::object());
  return summary;
}

namespace {

nlohmann::ordered_json write_summary(const std::filesystem::path& dir, const WalkTrialSpec& spec,
                                     std::uint64_t seed,
                                     const std::vector<WalkTrialOutcome>& outcomes,
                                     const nlohmann::json& extra, bool write_trials) {
  std::filesystem::create_directories(dir);
  nlohmann::ordered_json summary;
  summary["engine"] = spec.engine.engine;
  summary["speed_mps"] = spec.engine.speed_mps;
  summary["distance_m"] = spec.distance_m;
  summary["seed"] = seed;
  summary["control_dt_s"] = spec.engine.cycle_s;
  summary["parameters"] = make_walk_engine(spec.engine)->parameters();
  for (const auto& [k, v] : extra.items()) summary[k] = v;
  summary["trials"] = nlohmann::ordered_json::array();
  int completed = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& o = outcomes[i];
    const std::string name = trial_csv_name(i);
    if (o.recorded && write_trials) write_trial_csv(dir / name, o.record, TrialCsv::kWalk);
    nlohmann::ordered_json t;
    t["seed"] = o.seed;
    t["file"] = name;
    t["distance_m"] = o.distance_m;
    t["fell"] = o.fell;
    t["completed"] = o.completed;
    t["duration_s"] = o.duration_s;
    t["walking_time_s"] = o.walking_time_s;
    t["mean_speed_mps"] = o.mean_speed_mps;
    t["lateral_drift_m"] = o.lateral_drift_m;
    t["single_support_phases"] = o.single_support_phases;
    t["median_foot_slip_mm"] = o.median_foot_slip_mm;
    t["p95_foot_slip_mm"] = o.p95_foot_slip_mm;
    t["torso_height_range_m"] = o.torso_height_range_m;
    summary["trials"].push_back(t);
    if (o.completed) ++completed;
  }
  summary["completed"] = completed;
  write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace

nlohmann::json recorded_simulator(const nlohmann::json& walk_summary) {
  nlohmann::json out = nlohmann::json::object();
  if (!walk_summary.is_object()) return out;
  for (const char* key :
       {"physics", "physics_dt_s", "control_dt_s", "servo_damping", "solver_iterations"}) {
    if (walk_summary.contains(key)) out[key] = walk_summary[key];
  }
  return out;
}

std::string simulator_mismatch(const nlohmann::json& recorded, const nlohmann::json& playing) {
  if (!recorded.is_object() || !playing.is_object()) return "";
  std::string differs;
  for (const auto& [key, value] : recorded.items()) {
    if (!playing.contains(key) || playing[key] == value) continue;
    differs += (differs.empty() ? "" : ", ") + key + " " + value.dump() + " (now " +
               playing[key].dump() + ")";
  }
  return differs;
}

}  // namespace gaitcoach::controller
