#pragma once

#include <optional>
#include <string>
#include <vector>

#include "controller/uses.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/observation.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// One row per control cycle of a recorded trial (docs/recordings.md lists every column):
//   time_s, phase (0..1, -1 when the controller has none),
//   cmd_<Joint>_rad for every joint (the command written this cycle),
//   pos_<Joint>_rad for every joint (measured, through the encoder),
//   the sensor channels (sensor_channels.hpp),
//   ground truth: torso_x_m, torso_y_m, torso_z_m, torso_roll_rad, torso_pitch_rad,
//   torso_yaw_rad, l_sole_x_m .. r_sole_z_m, l_contact, r_contact (0/1).
std::vector<std::string> trial_columns();

class TrialRecorder {
 public:
  TrialRecorder();
  void add(const SensorFrame& frame, const JointCommand& command, std::optional<double> phase,
           const Observation& truth);
  const CsvTable& table() const { return table_; }

 private:
  CsvTable table_;
};

std::string command_column(Joint j);   // "cmd_LHipRoll_rad"
std::string position_column(Joint j);  // "pos_LHipRoll_rad"

// Reads a recorded trial, checking that every column of trial_columns() is there.
CsvTable read_trial(const std::filesystem::path& path);

// The file name of trial `index` of a recording or an evaluation: "trial_007.csv".
std::string trial_csv_name(std::size_t index);

}  // namespace gaitcoach::controller
