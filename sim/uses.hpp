#pragma once

// The rooms sim/ may use (docs/architecture.md), their names visible in gaitcoach::sim. The
// include-direction test checks the same arrows on the #include lines.

namespace gaitcoach::robot {}
namespace gaitcoach::sim {
using namespace gaitcoach::robot;
}  // namespace gaitcoach::sim
