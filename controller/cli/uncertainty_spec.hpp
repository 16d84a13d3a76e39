#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/sim_config.hpp"
#include "sim/uncertainty_config.hpp"

namespace gaitcoach::cli {

// What `gaitcoach uncertainty show` prints: every parameter of the uncertainty model
// (uncertainty_json), and beside them, under "sensor_noise_sigmas" and "carpet", the
// simulator's sensor noise (SensorNoiseConfig, which the sensor_noise source switches and
// scales) and the carpet (FloorConfig), which are fixed by the simulation.
nlohmann::ordered_json uncertainty_show_json(const UncertaintyConfig& config,
                                             const SimConfig& simulation = {});

// `--uncertainty SPEC` as every simulating command reads it: load_uncertainty, and also a file
// that `uncertainty show` wrote. Its "sensor_noise_sigmas" and "carpet" sections are for
// reading: each value given must be the simulator's own, else InputError naming the file and
// the key (an uncertainty file cannot change them, so an edited value would silently do
// nothing).
UncertaintyConfig load_uncertainty_spec(const std::string& spec);

// The six sources of the uncertainty model, as the uncertainty JSON names them: servo,
// sensor_noise, friction_patches, floor, mass, pushes.
const std::vector<std::string>& uncertainty_source_names();

// `base` with one source switched on at `scale` (0: no effect), the others as they were.
// Throws std::invalid_argument for a name that is not one of uncertainty_source_names().
UncertaintyConfig with_source_scaled(UncertaintyConfig base, const std::string& source,
                                     double scale);

}  // namespace gaitcoach::cli
