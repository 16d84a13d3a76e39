#pragma once

// A deliberate violation: a policy that sees the simulation.
#include <opencv2/core.hpp>
#include "sim/sim_robot.hpp"
