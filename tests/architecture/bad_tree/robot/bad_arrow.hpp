#pragma once

// A deliberate violation: ctest checks that include_direction.cmake fails on this tree.
#include "sim/sim_robot.hpp"
