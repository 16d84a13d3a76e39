#include "controller/cycle/trial_record.hpp"

#include <cstdio>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

std::string command_column(Joint j) {
  return "cmd_" + std::string(joint_name(j)) + "_rad";
}
std::string position_column(Joint j) {
  return "pos_" + std::string(joint_name(j)) + "_rad";
}

std::vector<std::string> trial_columns() {
  std::vector<std::string> c{"time_s", "phase"};
  for (const auto& info : joint_table()) c.push_back(command_column(info.joint));
  for (const auto& info : joint_table()) c.push_back(position_column(info.joint));
  for (const auto& name : sensor_channel_names()) c.push_back(name);
  for (const char* name :
       {"torso_x_m", "torso_y_m", "torso_z_m", "torso_roll_rad", "torso_pitch_rad", "torso_yaw_rad",
        "l_sole_x_m", "l_sole_y_m", "l_sole_z_m", "r_sole_x_m", "r_sole_y_m", "r_sole_z_m",
        "l_contact", "r_contact"}) {
    c.push_back(name);
  }
  return c;
}

TrialRecorder::TrialRecorder() {
  table_.columns = trial_columns();
}

void TrialRecorder::add(const SensorFrame& frame, const JointCommand& command,
                        std::optional<double> phase, const Observation& truth) {
  std::vector<double> row;
  row.reserve(table_.columns.size());
  row.push_back(frame.time_s);
  row.push_back(phase.value_or(-1.0));
  for (const auto& info : joint_table()) row.push_back(command.position_rad[info.joint]);
  for (const auto& info : joint_table()) row.push_back(frame.joint_position_rad[info.joint]);
  for (double v : sensor_channels(frame)) row.push_back(v);
  for (int k = 0; k < 3; ++k) row.push_back(truth.torso_position_m[k]);
  row.push_back(truth.torso_roll_rad);
  row.push_back(truth.torso_pitch_rad);
  row.push_back(truth.torso_yaw_rad);
  for (int k = 0; k < 3; ++k) row.push_back(truth.left_sole_m[k]);
  for (int k = 0; k < 3; ++k) row.push_back(truth.right_sole_m[k]);
  row.push_back(truth.left_contact ? 1.0 : 0.0);
  row.push_back(truth.right_contact ? 1.0 : 0.0);
  table_.rows.push_back(std::move(row));
}

CsvTable read_trial(const std::filesystem::path& path) {
  CsvTable t = read_csv(path);
  for (const auto& name : trial_columns()) t.column(name);
  return t;
}

std::string trial_csv_name(std::size_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "trial_%03zu.csv", index);
  return name;
}

}  // namespace gaitcoach::controller
