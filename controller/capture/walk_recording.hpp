#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "controller/capture/walk_trials.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Writes a recording of walk trials: DIR/trial_NNN.csv per trial and DIR/summary.json
// {"engine", "speed_mps", "distance_m", "seed", "parameters", "trials": [{"seed", "file",
// "distance_m", "fell", "completed", "duration_s", "mean_speed_mps", ...}], "completed"}.
// Returns the summary.
nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra = nlohmann::json::object());

}  // namespace gaitcoach::controller
