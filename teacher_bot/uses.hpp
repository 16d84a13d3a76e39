#pragma once

// The rooms teacher_bot/ may use (docs/architecture.md): the robot's vocabulary only, visible in
// gaitcoach::teacher. The include-direction test checks the same arrows on the #include lines.

namespace gaitcoach::robot {}
namespace gaitcoach::teacher {
using namespace gaitcoach::robot;
}  // namespace gaitcoach::teacher
