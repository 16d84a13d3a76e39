#pragma once

// A deliberate violation: a policy that sees the simulation.
#include "sim/sim_robot.hpp"
#include <opencv2/core.hpp>
