#include <iostream>

#include "controller/cli/command.hpp"
#include "controller/cli/uses.hpp"
#include "robot/error.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {
namespace {

int run_uncertainty(const Args& args) {
  const auto& words = args.positional();
  if (words.empty()) {
    throw InputError(
        "gaitcoach uncertainty: expected what to do: show (see gaitcoach uncertainty "
        "--help)");
  }
  if (words.front() != "show") {
    throw InputError("gaitcoach uncertainty: unknown sub-command '" + words.front() +
                     "' (expected show)");
  }
  if (words.size() > 1) {
    throw InputError("gaitcoach uncertainty show: unexpected argument '" + words[1] + "'");
  }
  const UncertaintyConfig config = load_uncertainty(args.str("uncertainty"));
  std::cout << uncertainty_show_json(config, SimConfig{}) << "\n";
  return 0;
}

}  // namespace

Command uncertainty_command() {
  Command c;
  c.name = "uncertainty";
  c.takes_positional = true;
  c.summary = "show the effective parameters of an uncertainty spec as JSON";
  c.usage = "show [--uncertainty none|default|FILE]";
  c.description =
      "`uncertainty show` prints every parameter of the uncertainty model that --uncertainty SPEC\n"
      "gives (docs/uncertainty.md), each source's enabled and scale included, as one JSON object,\n"
      "and beside them the simulator's fixed sensor noise sigmas (\"sensor_noise_sigmas\", which\n"
      "the sensor_noise source switches and scales) and carpet (\"carpet\"). The output is itself\n"
      "a valid --uncertainty FILE: edit the uncertainty parameters and pass it back; the two "
      "fixed\n"
      "sections must keep the simulator's values.";
  c.flags = {{"uncertainty", "SPEC",
              "none (a perfect world), default, or a JSON file of uncertainty parameters "
              "(docs/uncertainty.md)",
              "default"}};
  c.run = run_uncertainty;
  return c;
}

}  // namespace gaitcoach::cli
