#pragma once

#include <string>

#include "sim/sim_config.hpp"
#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// `--uncertainty SPEC`: "none", "default", or a JSON file giving any subset of the parameters
// over the defaults (docs/uncertainty.md), e.g.
//   {"scale": 0.5, "pushes": {"enabled": false}, "servo": {"backlash_rad": 0.004}}
// A top-level "base": "none" starts from everything off instead. Throws InputError naming the
// file and key for a missing or malformed file, an unknown key, a wrong type or a value out of
// range.
UncertaintyConfig load_uncertainty(const std::string& spec);

// Throws InputError, naming `where` and the parameter, if any value is out of its range.
void validate_uncertainty(const UncertaintyConfig& config, const std::string& where);

// Every parameter as a JSON document that load_uncertainty reads back to the same values.
std::string uncertainty_json(const UncertaintyConfig& config);

// What `gaitcoach uncertainty show` prints: uncertainty_json, and beside it, under
// "sensor_noise_sigmas" and "carpet", the simulation's sensor noise (which the sensor_noise
// source switches and scales) and its carpet, which the uncertainty model does not change.
// load_uncertainty reads it back; those two sections are for reading only, and a value in them
// other than the simulation's is refused, naming the key.
std::string uncertainty_show_json(const UncertaintyConfig& config, const SimConfig& simulation);

}  // namespace gaitcoach::sim
