#pragma once

#include <string>

#include "sim/uncertainty_config.hpp"

namespace gaitcoach {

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

}  // namespace gaitcoach
