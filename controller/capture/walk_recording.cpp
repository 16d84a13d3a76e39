#include "controller/capture/walk_recording.hpp"

#include <cstdio>

#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::controller {

nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra) {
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
    if (o.recorded) write_trial_csv(dir / name, o.record, TrialCsv::kWalk);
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

}  // namespace gaitcoach::controller
