#pragma once

#include "controller/cli/uses.hpp"

namespace gaitcoach::cli {

// The gaitcoach command line: `gaitcoach COMMAND [FLAGS]`. Returns the process exit status.
int run(int argc, char** argv);

}  // namespace gaitcoach::cli
