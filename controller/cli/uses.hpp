#pragma once

// The command line is the wiring (docs/architecture.md): it may use every room, and their names
// are visible in gaitcoach::cli.

namespace gaitcoach::robot {}
namespace gaitcoach::reports {}
namespace gaitcoach::controller {}
namespace gaitcoach::sim {}
namespace gaitcoach::teacher {}
namespace gaitcoach::cli {
using namespace gaitcoach::robot;
using namespace gaitcoach::reports;
using namespace gaitcoach::controller;
using namespace gaitcoach::sim;
using namespace gaitcoach::teacher;
}  // namespace gaitcoach::cli
