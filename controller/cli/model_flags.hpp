#pragma once

#include <vector>

#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"
#include "robot/model.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach::cli {

// --urdf, --package-path, --collision: which robot model a simulating command loads.
std::vector<FlagSpec> model_flags();
RobotModel load_model(const Args& args);

// --seed, --physics-dt, --control-dt, --no-noise, --uncertainty: the simulation's configuration.
std::vector<FlagSpec> sim_flags();
SimConfig sim_config(const Args& args);

template <typename T>
void append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

}  // namespace gaitcoach::cli
