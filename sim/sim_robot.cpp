#include "sim/sim_robot.hpp"
