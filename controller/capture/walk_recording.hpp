#pragma once

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "controller/capture/walk_trials.hpp"
#include "controller/uses.hpp"
#include "robot/io/run_journal.hpp"

namespace gaitcoach::controller {

// Writes a recording of walk trials: DIR/trial_NNN.csv per trial and DIR/summary.json
// {"engine", "speed_mps", "distance_m", "seed", "parameters", "trials": [{"seed", "file",
// "distance_m", "fell", "completed", "duration_s", "mean_speed_mps", ...}], "completed"}.
// Returns the summary.
nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra = nlohmann::json::object());

// Walk trials kept in a run journal as each ends (`walk --resume`): the trial's CSV written in
// its place, DIR/trial_NNN.csv, then the journal's trial_NNN.json, its outcome with every
// number in exact form.
class JournalWalkStore : public WalkTrialStore {
 public:
  // A prefix tells several sets of walk trials of one run apart (sensitivity's cells); their
  // names in the journal are PREFIXtrial_NNN.
  JournalWalkStore(RunJournal& journal, std::filesystem::path dir, std::string prefix = "")
      : journal_(journal), dir_(std::move(dir)), prefix_(std::move(prefix)) {}
  // Throws InputError naming the file for an entry that does not read back.
  std::optional<WalkTrialOutcome> kept(std::size_t index) const override;
  void keep(std::size_t index, const WalkTrialOutcome& outcome) override;
  int kept_count() const { return kept_count_; }

 private:
  RunJournal& journal_;
  std::filesystem::path dir_;
  std::string prefix_;
  mutable std::atomic<int> kept_count_{0};
};

// The same for trials a JournalWalkStore kept: their CSVs are in place already; writes
// summary.json and finishes the journal.
nlohmann::ordered_json write_walk_recording(const std::filesystem::path& dir,
                                            const WalkTrialSpec& spec, std::uint64_t seed,
                                            const std::vector<WalkTrialOutcome>& outcomes,
                                            const nlohmann::json& extra, RunJournal& journal);

// The simulator settings a walk recording's summary.json names (engine, physics and control
// steps, servo damping, solver iterations), for the cycle captured from it: a cycle plays back
// the walk of the step it was recorded at (docs/performance.md, "The 2 ms step"). Empty for a
// recording that names none.
nlohmann::json recorded_simulator(const nlohmann::json& walk_summary);

// A line saying how `recorded` (a cycle's recorded_simulator) differs from the settings a run
// plays it with (the same keys), or "" when nothing it names differs.
std::string simulator_mismatch(const nlohmann::json& recorded, const nlohmann::json& playing);

}  // namespace gaitcoach::controller
