#pragma once

#include <string>
#include <vector>

#include "controller/cli/uses.hpp"
#include "sim/uncertainty_config.hpp"

namespace gaitcoach::cli {

// The six sources of the uncertainty model, as the uncertainty JSON names them: servo,
// sensor_noise, friction_patches, floor, mass, pushes.
const std::vector<std::string>& uncertainty_source_names();

// `base` with one source switched on at `scale` (0: no effect), the others as they were.
// Throws std::invalid_argument for a name that is not one of uncertainty_source_names().
UncertaintyConfig with_source_scaled(UncertaintyConfig base, const std::string& source,
                                     double scale);

}  // namespace gaitcoach::cli
