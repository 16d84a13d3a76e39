#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Phase 1 of the papers: from recorded trials of a walk engine, one walk cycle wc_j(t) and the
// sensor model μ_s(t), σ_s(t).
//
// Segmentation (docs/capture.md): a walk cycle starts at a configuration of the joints and ends
// when the same configuration is reached again.
//  - With the engine's phase (the records' phase, 0..1 per cycle), a cycle is the
//    stretch between two wraps of the phase.
//  - Without it, the period comes from the autocorrelation of the 12 Joints' commands, and each
//    cycle ends where the commands come back closest to the configuration it started at.
// The first `skip_cycles` cycles of a trial (the start from standing), its last
// `skip_last_cycles` complete ones (the engine was asked to stop in it: the ZMP walk's preview
// control already slows for the end) and any cycle far from the median length are left out. Each
// cycle is resampled to T timesteps by linear interpolation over its own duration; T is the median
// cycle length in control periods unless given.
struct CaptureOptions {
  int T = 0;  // 0: the median cycle length
  int skip_cycles = 1;
  int skip_last_cycles = 1;
  bool use_phase = true;  // false forces the periodicity method
  // > 1: also the model of the readings smoothed by a running mean over this many control
  // cycles (rows of the recording), as Algorithm 1 smooths S; the cycle directory's
  // smoothed_sensor_model. 0 or 1: none.
  int smoothing_window = 0;
};

struct RecordedTrial {
  std::string name;                  // for cycle.json and messages
  std::vector<TrialRecord> records;  // a walk engine's trial (TrialCsv::kWalk)
};

struct CaptureResult {
  CycleDirectory cycle;
  std::string method;  // "phase" or "periodicity"
  int cycles_averaged = 0;
  double period_s = 0.0;  // median cycle duration
};

CaptureResult capture_cycle(const std::vector<RecordedTrial>& trials,
                            const CaptureOptions& options);

// Reads DIR/summary.json and the trials it lists; keeps those that completed their distance.
// `skipped` receives the names of the ones left out and why.
std::vector<RecordedTrial> load_completed_trials(const std::filesystem::path& dir,
                                                 nlohmann::json& summary,
                                                 std::vector<std::string>& skipped);

}  // namespace gaitcoach::controller
