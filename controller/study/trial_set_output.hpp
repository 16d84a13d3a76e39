#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "controller/evaluation/evaluation.hpp"
#include "controller/uses.hpp"
#include "reports/history.hpp"

namespace gaitcoach::controller {

// Where an evaluated trial set is kept and what is said of it beyond its results: the one form
// in which `gaitcoach evaluate` and the pipeline keep their evaluations.
struct TrialSetOutput {
  // trials/trial_NNN.csv (each recorded trial in its CSV form), trials.csv and evaluation.json.
  std::filesystem::path dir;
  // evaluation.json's fields beside the results (write_evaluation); "commit" is added.
  nlohmann::json extra = nlohmann::json::object();
  // The results history's row of the run: when, the configuration's hash, the scenario and
  // the cell; the commit is filled in. The pipeline's hash is "pipeline", evaluate's that of its
  // flags (cli/cmd_evaluate.cpp).
  RunInfo info;
};

// Writes the trial files, evaluation.json (both atomically) and the history's row, in this
// order. Returns the run's id in the history.
std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history);

}  // namespace gaitcoach::controller
