#pragma once

// Tests may use every room (docs/architecture.md): their names, visible in gaitcoach.

namespace gaitcoach::robot {}
namespace gaitcoach::sim {}
namespace gaitcoach::teacher {}
namespace gaitcoach::reports {}
namespace gaitcoach::controller {}
namespace gaitcoach::cli {}
namespace gaitcoach {
using namespace gaitcoach::robot;
using namespace gaitcoach::sim;
using namespace gaitcoach::teacher;
using namespace gaitcoach::reports;
using namespace gaitcoach::controller;
}  // namespace gaitcoach
