#include "sim/random_streams.hpp"

#include "robot/io/fnv1a.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

// SplitMix64's finaliser: nearby inputs (seeds 1, 2, 3 ...) give unrelated outputs.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

std::mt19937_64 source_stream(std::uint64_t seed, std::string_view source) {
  return std::mt19937_64(mix(mix(seed) ^ fnv1a(source)));
}

}  // namespace gaitcoach::sim
