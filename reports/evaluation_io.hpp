#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "reports/results.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// evaluation.json: {"policy", "engine", "trained_on", "cycle", "course_cm", "seed",
// "uncertainty", "trials": [{"seed", "distance_cm", "fell", "time_s", "fall_direction"}...],
// "median_cm", "q1_cm", "q3_cm", "min_cm", "max_cm", "finished"} plus whatever `extra` holds.
// One trial as evaluation.json holds it: {"seed", "distance_cm", "fell", "time_s",
// "fall_direction"}, with "control_cycles" and "corrected_cycles" when known.
nlohmann::ordered_json trial_to_json(const TrialResult& trial);
nlohmann::ordered_json evaluation_to_json(const Evaluation& evaluation,
                                          const nlohmann::json& extra = nlohmann::json::object());
// Throws InputError naming the source and the field for a missing or mistyped field or a
// non-finite distance.
Evaluation evaluation_from_json(const nlohmann::json& j, const std::string& source);

// Writes DIR/evaluation.json and DIR/trials.csv (one row per trial), each atomically.
void write_evaluation(const std::filesystem::path& dir, const Evaluation& evaluation,
                      const nlohmann::json& extra = nlohmann::json::object());
// Reads DIR/evaluation.json (DIR may also be the file itself).
Evaluation read_evaluation(const std::filesystem::path& dir);
// DIR/evaluation.json (or DIR itself when it is a file) and its parsed document, whose fields
// beyond the Evaluation's (the simulation's steps, the policy's options) callers may want.
std::filesystem::path evaluation_json_path(const std::filesystem::path& dir);
nlohmann::json read_evaluation_json(const std::filesystem::path& dir);

}  // namespace gaitcoach::reports
