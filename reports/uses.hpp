#pragma once

// The rooms reports/ may use (docs/architecture.md): the robot's vocabulary (errors, file I/O),
// visible in gaitcoach::reports. The include-direction test checks the same arrows on the
// #include lines.

namespace gaitcoach::robot {}
namespace gaitcoach::reports {
using namespace gaitcoach::robot;
}  // namespace gaitcoach::reports
