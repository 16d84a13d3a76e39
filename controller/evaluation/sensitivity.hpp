#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "controller/capture/walk_trials.hpp"
#include "controller/cycle/policy.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/uses.hpp"
#include "reports/results.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// How far a walk cycle's playback gets as each source of uncertainty alone grows
// (`gaitcoach sensitivity`, docs/uncertainty.md): for every source and every scale, the
// playback on the same seeded trials in a world where only that source has changed from the
// base; and, when asked, whether the walk engine itself completes a short walk in that world.

// One cell of the sweep: one source at one scale (0: that source has no effect).
struct SensitivityCell {
  std::string source;
  double scale = 1.0;
};

// What the command line wires in for a cell: robots of that world, its uncertainty parameters
// for the record (uncertainty_json), and a short label of it for the results history.
struct SensitivityCellSetup {
  RobotFactory factory;
  nlohmann::ordered_json uncertainty;
  std::string label;
};
using SensitivitySetupFunction = std::function<SensitivityCellSetup(const SensitivityCell&)>;

struct SensitivitySpec {
  std::vector<std::string> sources;  // in the order given; each with every scale
  std::vector<double> scales;
  int trials = 10;
  std::uint64_t seed = 1;  // trial i of every cell runs with seed + i
  int threads = 1;
  double course_m = 11.3;
  double max_time_s = 600.0;  // a playback trial that neither falls nor finishes stops here
  // The walk engine's own completion of engine->distance_m on the same seeds; none: not run.
  std::optional<WalkTrialSpec> engine;
  // Where a cell's playback and engine trials are kept as they end and found again when a
  // killed sweep is resumed (`sensitivity --resume`), by the cell's index in `cells`; none: not
  // kept. Asked once per cell before the first trial.
  std::function<TrialStore*(std::size_t cell)> playback_store;
  std::function<WalkTrialStore*(std::size_t cell)> engine_store;
};

struct SensitivityCellResult {
  SensitivityCell cell;
  nlohmann::ordered_json uncertainty;
  std::string label;
  Evaluation evaluation;  // the playback's trials in seed order (policy, course, seed filled)
  int timed_out = 0;      // playback trials stopped by max_time_s
  std::vector<WalkTrialOutcome> engine_trials;  // with spec.engine, in seed order, unrecorded
  std::optional<int> engine_completed() const;  // nullopt without the engine
};

struct SensitivityResult {
  SensitivitySpec spec;
  std::vector<SensitivityCellResult> cells;  // source by source, each with the scales in order
};

// Runs every (cell, trial) — the playback's and the engine's — in one parallel_map over
// spec.threads threads: each depends on its cell's world and its seed alone, so the result is
// the same at any thread count. A cell's playback trials are those `gaitcoach evaluate` runs in
// that world. Calls `setup` for every cell before simulating anything, so a cell it refuses
// (InputError) costs nothing. Throws InputError for no sources, no scales, fewer than one
// trial or a course of 0 m.
SensitivityResult run_sensitivity(
    const WalkPolicy& playback, const SensitivitySetupFunction& setup, const SensitivitySpec& spec,
    const std::function<void(std::size_t done, std::size_t total)>& progress = {});

// `--sources`: a comma-separated list of names out of `allowed`, none empty or twice. Throws
// InputError naming --sources, the bad entry and the allowed names.
std::vector<std::string> parse_source_list(const std::string& text,
                                           const std::vector<std::string>& allowed);
// `--scales`: comma-separated numbers from 0 to max_scale, none twice. Throws InputError naming
// --scales, the bad entry and what is allowed.
std::vector<double> parse_scale_list(const std::string& text, double max_scale);

// sensitivity.csv: one row per cell: source,scale,trials,median_cm,q25_cm,q75_cm,finished,
// engine_completed (empty without the engine). Quartiles as summarize() computes them.
std::string sensitivity_csv(const SensitivityResult& result);
// sensitivity.json: `configuration` (what the command ran with) followed by "cells": per cell
// the CSV's numbers, the cell's uncertainty parameters, every playback trial and every engine
// trial. Holds no clock time, so the same run gives the same file.
nlohmann::ordered_json sensitivity_json(const SensitivityResult& result,
                                        const nlohmann::ordered_json& configuration);
// The table printed on stdout.
std::string sensitivity_table(const SensitivityResult& result);
// sensitivity.png, encoded: the median distance against the scale, one line per source, the
// quartiles as error bars (reports/sensitivity_figure.hpp). `subtitle` goes above the axes.
std::string sensitivity_png(const SensitivityResult& result, const std::string& subtitle);

}  // namespace gaitcoach::controller
