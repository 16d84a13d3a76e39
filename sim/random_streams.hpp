#pragma once

#include <cstdint>
#include <random>
#include <string_view>

#include "sim/uses.hpp"

namespace gaitcoach::sim {

// One random stream per source of uncertainty, derived from the trial's seed and the source's
// name, so that a source's draws do not depend on which other sources exist or are on.
std::mt19937_64 source_stream(std::uint64_t seed, std::string_view source);

}  // namespace gaitcoach::sim
