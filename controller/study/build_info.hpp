#pragma once

#include <string>

#include "controller/uses.hpp"

namespace gaitcoach::controller {

// The binary's version and the git commit it was built from, for reports and the history.
std::string version();
std::string git_commit();

}  // namespace gaitcoach::controller
