#include "controller/cli/command.hpp"

namespace gaitcoach::cli {

Command stand_command() {
  Command c;
  c.name = "stand";
  c.summary = "stand the simulated Nao on carpet and report how it stands";
  c.usage = "--seconds S [--json]";
  c.flags = {{"seconds", "S", "simulated seconds to stand", "10"}};
  c.run = [](const Args&) { return 1; };
  return c;
}

}  // namespace gaitcoach::cli
