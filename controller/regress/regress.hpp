#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "controller/evaluation/evaluation.hpp"
#include "controller/regress/scenario.hpp"
#include "controller/uses.hpp"
#include "reports/history.hpp"
#include "reports/paired.hpp"
#include "reports/results.hpp"
#include "reports/stats.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// The nightly stability regression (docs/nightly.md): run every cell of a scenario matrix,
// record it in the results history, and compare it with the baseline's same cell.
//
// In the history a cell's run has scenario = the scenario file's name and cell = the cell's
// name. The cells of one regress run share a label, kept after the configuration hash:
// RunInfo.config_hash = "<16 hex digits> regress/<run time>/<process id>". A regress run is
// named by the smallest history run id among its cells (the first cell recorded).

// Where the baseline comes from (--baseline):
//   latest   each cell's previous run of the same scenario in the history;
//   marked   each cell's marked baseline (History::mark_baseline, --update-baseline);
//   RUN_ID   the regress run that the history run RUN_ID belongs to;
//   FILE     a previous regress.json (or the directory holding it).
struct BaselineSpec {
  enum class Kind { kLatest, kMarked, kRun, kFile };
  Kind kind = Kind::kLatest;
  std::int64_t run_id = 0;
  std::filesystem::path file;
};
// "latest", "marked", a whole number, else an existing file or directory; InputError otherwise.
BaselineSpec parse_baseline_spec(const std::string& text);
std::string describe(const BaselineSpec& spec);

struct BaselineCell {
  Evaluation evaluation;
  std::string source;                  // "history run 12", "file runs/night-2/regress.json"
  std::optional<std::int64_t> run_id;  // when it is a run of the history
  std::string config_hash;             // the cell configuration's hash, without the label
};

struct Baselines {
  std::map<std::string, BaselineCell> cells;   // by cell name
  std::map<std::string, std::string> missing;  // cell name -> why there is none
};

// Every cell of `scenario` gets a baseline or a reason in `missing`. Throws InputError for a run
// id that is not in the history or not part of a regress run, and for a baseline file that
// cannot be read, is not JSON, or lacks a field (naming the file and the field).
// `own_label`, when given, is the label of the regress run asking (a resumed run that recorded
// some cells before it was killed): its own rows are never a baseline of `latest`.
Baselines resolve_baselines(const BaselineSpec& spec, const Scenario& scenario,
                            const History& history, const std::string& own_label = "");

// The label grouping a regress run's cells, and the configuration hash it is stored with.
std::string regress_config_hash(const std::string& cell_hash, const std::string& label);
std::optional<std::string> regress_label(const std::string& config_hash);  // none: not regress
std::string cell_config_hash(const std::string& config_hash);  // the hash without the label

// What the command line wires in for a cell: its simulated robots, and the hash of everything
// that configures them (cell, model, simulation).
struct CellSetup {
  RobotFactory factory;
  std::string config_hash;
};
using CellSetupFunction = std::function<CellSetup(const ScenarioCell&)>;

struct RegressOptions {
  BaselineSpec baseline;
  double alpha = 0.01;
  int threads = 1;
  bool update_baseline = false;  // mark every recorded cell as its cell's baseline
  std::string run_time;          // ISO-8601, for the history
  std::string git_commit;
  std::string label;  // groups this run's cells in the history; see regress_config_hash
  // A key unique to the run (a run journal's): cell i's row is recorded under RUN_KEY/i, once
  // also when a killed run is resumed. Empty: no key.
  std::string run_key;
  // Where cell i's trials are kept as they end and found again when a killed run is resumed
  // (`regress --resume`); none: not kept.
  std::function<TrialStore*(std::size_t cell)> cell_store;
};

enum class CellVerdict { kNoChange, kRegressed, kImproved, kMixed, kNoBaseline, kError };
std::string to_string(CellVerdict verdict);  // "~", "regressed", "improved", "mixed", ...
bool fails(CellVerdict verdict);             // regressed or mixed: some test is worse

struct CellReport {
  ScenarioCell cell;
  CellVerdict verdict = CellVerdict::kNoBaseline;
  std::string error;             // kError: why the cell did not run
  std::string missing_baseline;  // kNoBaseline: why there is no baseline
  double wall_time_s = 0.0;      // metadata for JUnit, never a result
  std::int64_t run_id = 0;       // in the history; 0 when not recorded
  std::string config_hash;       // without the label
  std::optional<Evaluation> current;
  std::optional<BaselineCell> baseline;
  std::optional<StabilityComparison> comparison;
  // The same comparison trial by trial (reports/paired.hpp), when baseline and current share
  // seeds, course and uncertainty. Information beside the verdict, not part of it: a build that
  // changes the numerics re-draws every trial of a chaotic walk, so its pairs differ as much as
  // two unpaired samples would, while a build that does not leaves them all tied.
  std::optional<PairedComparison> paired;
  bool config_changed = false;  // the baseline ran with another configuration hash
};

struct RegressReport {
  std::string scenario;  // the file's name
  std::filesystem::path scenario_file;
  std::string label;
  std::int64_t regress_run_id = 0;  // 0 when nothing was recorded
  std::string run_time;
  std::string git_commit;
  double alpha = 0.01;
  std::string baseline;  // describe(spec)
  bool baseline_updated = false;
  std::vector<CellReport> cells;

  int count(CellVerdict verdict) const;
  bool regressed() const;  // some cell fails()
  bool errors() const;
  double wall_time_s() const;
};

// Exit status of `gaitcoach regress`: 0 when no cell regressed, kExitRegressed when one did,
// kExitCellError when none regressed but a cell failed to run.
inline constexpr int kExitRegressed = 3;
inline constexpr int kExitCellError = 1;
int exit_status(const RegressReport& report);

// Loads every cell's cycle and policy and sets up its robots (InputError naming the scenario
// file and the cell on any problem), resolves the baselines, and only then runs the cells one
// after the other, each cell's trials in parallel on options.threads. Each cell is recorded in
// the history as soon as it has run; a cell that throws while running is reported as kError
// and the others still run. `log` gets one line per cell.
RegressReport run_regress(const Scenario& scenario, History& history, const RegressOptions& options,
                          const CellSetupFunction& setup,
                          const std::function<void(const std::string&)>& log = {});
// Only the cells' trials, each cell's kept in options.cell_store(i): one shard of a regress run
// (`--shard K/N`), which reads no baseline and writes no history. A cell that throws is logged
// and the others still run.
void run_regress_trials(const Scenario& scenario, const RegressOptions& options,
                        const CellSetupFunction& setup,
                        const std::function<void(const std::string&)>& log = {});

// The cell's runs of this scenario in the history, oldest first, for its trend figure.
std::vector<TrendPoint> cell_trend(const History& history, const std::string& scenario,
                                   const std::string& cell);

}  // namespace gaitcoach::controller
