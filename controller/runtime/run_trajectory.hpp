#pragma once

#include <vector>

#include "controller/runtime/run_loop.hpp"
#include "controller/uses.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::controller {

// `gaitcoach run --trajectory FILE.csv`: one row per control cycle,
//   cycle, time_s, safety_state, stiffness_max, cmd_<Joint>_rad for every joint (what the safety
//   layer passed to the robot), meas_<Joint>_rad for every joint (the frame's positions).
// safety_state is SafetyState as a number: 0 ramping up, 1 active, 2 ramping down, 3 safe,
// 4 stopped. Numbers round-trip exactly (write_csv), so two runs compare cell by cell.
CsvTable trajectory_table(const std::vector<RunCycle>& cycles);

}  // namespace gaitcoach::controller
