#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "controller/evaluation/evaluation.hpp"
#include "controller/uses.hpp"
#include "reports/history.hpp"
#include "robot/io/run_journal.hpp"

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

// An evaluation's trials kept in a run journal as each ends (`evaluate --resume`):
// PREFIXtrial_NNN.json, its result with every number in exact form, and PREFIXtrial_NNN.csv, its
// record in the CSV form of its recording, written before the JSON. A prefix tells several
// evaluations of one run apart (tune's candidates).
class JournalTrialStore : public TrialStore {
 public:
  explicit JournalTrialStore(RunJournal& journal, std::string prefix = "")
      : journal_(journal), prefix_(std::move(prefix)) {}
  // Throws InputError naming the file for an entry that does not read back.
  std::optional<EvaluatedTrial> kept(std::size_t index) const override;
  void keep(std::size_t index, const EvaluatedTrial& trial) override;
  // How many trials kept() found.
  int kept_count() const { return kept_count_; }

 private:
  std::string entry_name(std::size_t index) const;

  RunJournal& journal_;
  std::string prefix_;
  mutable std::atomic<int> kept_count_{0};
};

// Writes the trial files, evaluation.json (both atomically) and the history's row, in this
// order. Returns the run's id in the history.
std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history);
// The same for a run whose trials a JournalTrialStore kept: the trial files are the journal's
// bytes, the history's row is recorded once under the journal's key and start time (also when a
// run killed after recording it is resumed), and the journal is finished with the run's id.
std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history, RunJournal& journal);

}  // namespace gaitcoach::controller
