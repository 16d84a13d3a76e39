#pragma once

#include <functional>
#include <string>
#include <vector>

#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"

namespace gaitcoach::cli {

struct Command {
  std::string name;
  std::string summary;      // one line for `gaitcoach --help`
  std::string usage;        // after `gaitcoach NAME`
  std::string description;  // a paragraph for `gaitcoach NAME --help`
  std::vector<FlagSpec> flags;
  std::function<int(const Args&)> run;
  // Whether the command reads arguments that are not flags (capture's trial folders, report's
  // evaluations, uncertainty's `show`); for any other a stray word is refused, not ignored.
  bool takes_positional = false;
};

// Each subcommand lives in its own cmd_*.cpp.
Command stand_command();
Command soles_command();
Command walk_command();
Command capture_command();
Command demonstrate_command();
Command train_command();
Command evaluate_command();
Command tune_command();
Command compare_command();
Command rescue_command();
Command report_command();
Command film_command();
Command pipeline_command();
Command regress_command();
Command sim_robot_command();
Command run_command();
Command sensitivity_command();
Command uncertainty_command();
Command record_hands_command();

// Every subcommand, in the order `gaitcoach --help` lists them.
std::vector<Command> all_commands();

std::string version_string();

}  // namespace gaitcoach::cli
