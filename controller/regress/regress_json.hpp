#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "controller/regress/regress.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// regress.json: what a regress run found, machine-readable, and usable as a FILE baseline.
//   {"format": "gaitcoach-regress", "version": 1, "scenario", "scenario_file", "regress_run",
//    "label", "run_time", "git_commit", "gaitcoach", "alpha", "baseline", "baseline_updated",
//    "exit_status", "summary": {"cells", "no_change", "regressed", "improved", "mixed",
//    "no_baseline", "errors"},
//    "cells": [{"name", "verdict", "wall_time_s", "run_id", "config_hash", "config_changed",
//               "config": {the scenario cell}, "error", "missing_baseline",
//               "current": {"trials", "finished", "median_cm"} | null,
//               "baseline": {"source", "run_id", "config_hash", "trials", "finished",
//                            "median_cm"} | null,
//               "distance": {"test", "method", "u", "p_two_sided", "p_current_lower",
//                            "p_current_higher", "median_baseline_cm", "median_current_cm",
//                            "median_change_cm", "median_change_percent", "change"} | null,
//               "finishes": {"test", "p_two_sided", "p_less", "p_greater", "baseline_rate",
//                            "current_rate", "change"} | null,
//               "evaluation": evaluation.json of the current run | null}, ...]}
inline constexpr const char* kRegressFormat = "gaitcoach-regress";
inline constexpr int kRegressFormatVersion = 1;

nlohmann::ordered_json regress_to_json(const RegressReport& report);

// The cells of a regress.json as baselines (`path` may be the file or its directory). Cells
// without an evaluation (they failed to run) are listed in `unusable` with the reason. Throws
// InputError naming the file and the field when the file is missing, not JSON, not a
// regress.json, or a cell's fields are missing or mistyped.
struct RegressFileCells {
  std::filesystem::path path;
  std::map<std::string, BaselineCell> cells;
  std::map<std::string, std::string> unusable;
};
RegressFileCells read_regress_json(const std::filesystem::path& path);

}  // namespace gaitcoach::controller
