#pragma once

// The rooms controller/ may use everywhere (docs/architecture.md): the robot and the result
// data, visible in gaitcoach::controller. The teacher (gaitcoach::teacher) is written out by
// name where phases 2 and 3 and the study hand it the robot; the simulation only in cli/.
// The include-direction test checks the same arrows on the #include lines.

namespace gaitcoach::robot {}
namespace gaitcoach::reports {}
namespace gaitcoach::controller {
using namespace gaitcoach::robot;
using namespace gaitcoach::reports;
}  // namespace gaitcoach::controller
