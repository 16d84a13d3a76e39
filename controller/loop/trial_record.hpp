#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controller/cycle/policy.hpp"
#include "controller/cycle/sensor_channels.hpp"
#include "controller/loop/trial_loop.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/uses.hpp"
#include "robot/foot_correction.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/observation.hpp"

namespace gaitcoach::controller {

// One control cycle of a trial as every recording keeps it: what the trial loop read and wrote,
// what the controller says it did with the command, and what a watcher saw. A field a trial has
// nothing to say in is empty. The CSV forms below write a selection of the fields
// (docs/recordings.md lists every column).
struct TrialRecord {
  long cycle = 0;       // control cycles since the trial began, from 0
  double time_s = 0.0;  // the frame's time, on the robot's clock
  // A walk engine's position in its own cycle, 0..1, while it steps (CycleController::phase).
  std::optional<double> phase;
  // The walk-cycle position of the command, -1 while coming from standing or for a controller
  // that plays no walk cycle (CycleController::cycle_position).
  int t = -1;
  // What was written; empty on the cycle that ended the trial before its write.
  std::optional<JointCommand> command;
  JointArray<double> measured_rad{};  // the frame's joint positions (encoders)
  SensorReading sensors{};            // sensor_channels(frame)
  std::optional<Observation> seen;    // ground truth, on a watched robot
  // What the controller did with the command (CycleController's recording queries).
  std::optional<bool> corrected;             // this cycle's command was corrected
  std::optional<bool> gate_open;             // the anomaly gate found a sensor outside its band
  std::optional<FootCorrection> correction;  // the displacement of the feet applied, mm
  std::optional<SafetyState> safety;         // the real robot's safety layer after the write
};

// Makes a trial's records, one per cycle of the trial loop, from the loop's cycle and the
// controller's answers to its recording queries. `corrected` is whether the controller's count
// of corrected cycles went up since the last record.
class TrialRecorder {
 public:
  explicit TrialRecorder(const CycleController& controller) : controller_(controller) {}
  TrialRecord record(const LoopCycle& cycle);

 private:
  const CycleController& controller_;
  long corrected_before_ = 0;
};

// The CSV forms of a trial's records: one vocabulary of columns, each named and computed in one
// place, and the selections of it the files have always held. Numbers round-trip exactly
// (write_csv); an empty field is written as nan, a phase as -1.
enum class TrialCsv {
  // `gaitcoach walk`'s trial_NNN.csv: time_s, phase, cmd_ and pos_ of the 26 joints, the sensor
  // channels, the ground-truth torso, soles and contacts.
  kWalk,
  // An evaluation's trial recorded with path: time_s, t, the ground-truth torso.
  kPath,
  // An evaluation's trial recorded in full: the path's columns, cmd_ and pos_ of the papers' 12
  // joints, the sensor channels, corrected, gate_open and the correction of the feet.
  kFull,
  // `gaitcoach run --trajectory`: cycle, time_s, safety_state (SafetyState as a number),
  // stiffness_max, cmd_ of the 26 joints (what the safety layer passed on) and their measured
  // positions, named meas_ there.
  kRun,
};
std::vector<std::string> trial_csv_columns(TrialCsv form);
CsvTable trial_table(const std::vector<TrialRecord>& records, TrialCsv form);

// The rows of `form` made one record at a time, as the records come: for a trial that may go on
// for long (a run on the real robot until it is stopped), only the numbers are kept.
class TrialRows {
 public:
  explicit TrialRows(TrialCsv form);
  ~TrialRows();
  void add(const TrialRecord& record);
  const CsvTable& table() const { return table_; }

 private:
  struct Columns;
  std::unique_ptr<const Columns> columns_;
  CsvTable table_;
};
// Written atomically, as write_csv writes.
void write_trial_csv(const std::filesystem::path& path, const std::vector<TrialRecord>& records,
                     TrialCsv form);
// Reads a file of `form` back: the fields its columns hold (a negative phase is none, nan is an
// empty field; kRun's stiffness_max is every joint's stiffness). Throws InputError naming the
// file for what read_csv refuses and for a column of the form that is missing.
std::vector<TrialRecord> read_trial_csv(const std::filesystem::path& path, TrialCsv form);

// The sensors of every record, in order (for smoothed_readings).
std::vector<SensorReading> sensor_readings(const std::vector<TrialRecord>& records);

std::string command_column(Joint j);   // "cmd_LHipRoll_rad"
std::string position_column(Joint j);  // "pos_LHipRoll_rad"

// The file name of trial `index` of a recording or an evaluation: "trial_007.csv".
std::string trial_csv_name(std::size_t index);

}  // namespace gaitcoach::controller
