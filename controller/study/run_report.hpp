#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "controller/loop/trial_record.hpp"
#include "controller/uses.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::controller {

// The report of a pipeline run (`gaitcoach report --run DIR`): reads what the run wrote
// (summary.json, walks/, cycles/, evaluations/, and advice/ and demos/ when they exist), draws
// every figure it has the data for, and writes one self-contained folder: index.html, summary.md
// and the PNGs with the CSV of each. A figure whose data the run does not hold is left out and
// named in the page's notes, never linked.

// Re-simulating a trial to film it needs the simulation, which only the command line wires in:
// the caller hands the report a filmer, and without one the report has no filmstrips.
struct FilmRequest {
  std::filesystem::path evaluation_dir;
  int trial_index = 0;
  std::filesystem::path png;  // the filmstrip to write
  int every_cycles = 25;
  std::string title;
};
struct FilmOutcome {
  int frames = 0;
  double distance_cm = 0.0;  // of the re-simulated trial
  bool fell = false;
  double time_s = 0.0;
  // Every cycle of the re-simulated trial with the sensor channels (the evaluation's "full"
  // record), for the accelerometer figure of a walk losing its balance.
  std::vector<TrialRecord> record;
};
using TrialFilmer = std::function<FilmOutcome(const FilmRequest&)>;

struct RunReportOptions {
  TrialFilmer filmer;          // empty: no filmstrips
  int film_every_cycles = 25;  // at least; raised so that a filmstrip has at most max_film_frames
  int max_film_frames = 36;
  std::string joint = "LAnkleRoll";  // of the command-vs-actual figure
  double joint_window_s = 3.0;
  double window_s = 4.0;  // of the accelerometer figure
};

struct RunReport {
  std::filesystem::path dir;                   // the report folder
  std::filesystem::path index_html;            // dir / index.html
  std::vector<std::filesystem::path> figures;  // PNGs, relative to dir
  std::vector<std::string> notes;              // what was left out and why
};

// Writes the report of RUN_DIR into OUT_DIR (replacing an older report there only once the new
// one is complete). Throws InputError for a missing run folder or summary.json, a policy without
// trials, a distance that is not a finite number, or any unreadable file the report needs; then
// OUT_DIR is left as it was.
RunReport write_run_report(const std::filesystem::path& run_dir,
                           const std::filesystem::path& out_dir,
                           const RunReportOptions& options = {});

}  // namespace gaitcoach::controller
