#include "controller/runtime/run_trajectory.hpp"
#include "controller/uses.hpp"

#include <string>

namespace gaitcoach::controller {

CsvTable trajectory_table(const std::vector<RunCycle>& cycles) {
  CsvTable table;
  table.columns = {"cycle", "time_s", "safety_state", "stiffness_max"};
  for (const JointInfo& info : joint_table()) {
    table.columns.push_back("cmd_" + std::string(info.name) + "_rad");
  }
  for (const JointInfo& info : joint_table()) {
    table.columns.push_back("meas_" + std::string(info.name) + "_rad");
  }
  table.rows.reserve(cycles.size());
  for (const RunCycle& c : cycles) {
    std::vector<double> row{static_cast<double>(c.index), c.time_s,
                            static_cast<double>(static_cast<int>(c.state)), c.max_stiffness};
    row.reserve(table.columns.size());
    for (const JointInfo& info : joint_table()) row.push_back(c.commanded_rad[info.joint]);
    for (const JointInfo& info : joint_table()) row.push_back(c.measured_rad[info.joint]);
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace gaitcoach::controller
