#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "controller/regress/regress.hpp"
#include "controller/uses.hpp"
#include "reports/history.hpp"
#include "reports/junit_xml.hpp"

namespace gaitcoach::controller {

// What people read of a regress run. Every table has one row per cell: baseline and current
// median distance, the median change (only when the Mann–Whitney test is significant at alpha,
// otherwise "~"), both p-values, the finishes of baseline and current, the verdict.

// Plain text for a terminal, followed by notes (missing baselines, errors, configuration changes)
// and one summary line.
std::string regress_table(const RegressReport& report);

// The report page: run facts, the table, the notes, and the trend figure trend_<cell>.png of
// each cell named in `trend_cells`.
std::string regress_markdown(const RegressReport& report,
                             const std::vector<std::string>& trend_cells);

// One <testsuite> named after the scenario file, one <testcase> per cell (classname the scenario
// file's name, name the cell, time its wall time): <failure type="regression"> with the numbers
// for a cell that regressed (or is mixed), <error> for a cell that did not run, <skipped> for a
// cell without a baseline.
JUnitSuite regress_junit(const RegressReport& report);

// Writes DIR/regress.json, DIR/trend_<cell>.png and .csv for every cell the history holds runs
// of (the baseline compared with and the cell's marked baseline marked), and DIR/regress.md,
// each atomically. Creates DIR.
void write_regress_outputs(const std::filesystem::path& dir, const RegressReport& report,
                           const History& history);

}  // namespace gaitcoach::controller
