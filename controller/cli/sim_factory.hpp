#pragma once

#include <string>

#include "controller/cli/uses.hpp"
#include "robot/model.hpp"
#include "robot/observation.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach::cli {

// The simulated robot of a trial: the model and configuration, with the trial's seed.
RobotFactory sim_factory(const RobotModel& model, const SimConfig& config);

// UTC now as ISO-8601, for the results history's run time (metadata, never a result).
std::string iso_now();

// A short stable hash of a JSON configuration, for the results history.
std::string config_hash(const std::string& canonical_json);

}  // namespace gaitcoach::cli
