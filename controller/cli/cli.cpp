#include "controller/cli/cli.hpp"

#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "controller/cli/command.hpp"
#include "controller/cli/uses.hpp"
#include "controller/study/build_info.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {

std::vector<Command> all_commands() {
  return {
      stand_command(),       soles_command(),       walk_command(),         capture_command(),
      demonstrate_command(), train_command(),       evaluate_command(),     tune_command(),
      compare_command(),     rescue_command(),      sensitivity_command(),  report_command(),
      film_command(),        pipeline_command(),    regress_command(),      sim_robot_command(),
      run_command(),         uncertainty_command(), record_hands_command(),
  };
}

std::string version_string() {
  return "gaitcoach " + version() + " (commit " + git_commit() + ")";
}

namespace {

void print_overview(std::ostream& out) {
  out << "usage: gaitcoach COMMAND [FLAGS]\n\n"
         "gaitcoach teaches a Nao humanoid a more stable walk, unattended: it records a walk\n"
         "engine, plays its walk cycle back, lets a synthetic teacher advise and correct it, "
         "learns\n"
         "a correction policy, and measures distance walked before falling, on a Bullet Nao or on\n"
         "the real robot over LoLA.\n\ncommands:\n";
  for (const auto& c : all_commands()) {
    std::string name = "  " + c.name;
    name.resize(16, ' ');
    out << name << c.summary << "\n";
  }
  out << "\n`gaitcoach COMMAND --help` explains every flag of a command.\n"
         "  --version     print the version and commit\n";
}

// An error is one line: a message quoting a file's text (a key, a cell, a parser's excerpt)
// may hold a line break or another control character, shown escaped instead.
std::string one_line(std::string_view message) {
  std::string out;
  out.reserve(message.size());
  for (const char c : message) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += '?';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

int run(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_overview(std::cout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << version_string() << "\n";
    return 0;
  }
  for (const auto& command : all_commands()) {
    if (command.name != args[0]) continue;
    Args parsed(command.name, command.flags);
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    for (const auto& a : rest) {
      if (a == "--help" || a == "-h") {
        std::cout << parsed.help_text(command.summary + "\n\n" + command.description,
                                      command.usage);
        return 0;
      }
    }
    try {
      parsed.parse(rest);
      if (!command.takes_positional && !parsed.positional().empty()) {
        throw InputError("gaitcoach " + command.name + ": unexpected argument '" +
                         parsed.positional().front() + "' (every value is given by a flag; see " +
                         "gaitcoach " + command.name + " --help)");
      }
      return command.run(parsed);
    } catch (const InputError& e) {
      std::cerr << "error: " << one_line(e.what()) << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "error: gaitcoach " << command.name << ": " << one_line(e.what()) << "\n";
      return 1;
    }
  }
  std::cerr << "error: unknown command '" << args[0] << "' (see gaitcoach --help)\n";
  return 2;
}

}  // namespace gaitcoach::cli
