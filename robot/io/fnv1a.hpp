#pragma once

#include <bit>
#include <cstdint>
#include <string_view>

namespace gaitcoach::robot {

// FNV-1a, 64 bits: the one hash behind the seeded random streams, the simulation's state hash,
// the configuration hashes and the plots' fallback colours.
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ull;
// The published 64-bit offset basis; the plots' fallback palette uses it.
inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ull;
// The basis the random streams, the state hash and the configuration hashes were written with:
// the published one with its last digit missing. Every seeded stream depends on it, so it stays.
inline constexpr std::uint64_t kSeedFnvBasis = 1469598103934665603ull;

class Fnv1a {
 public:
  constexpr explicit Fnv1a(std::uint64_t basis = kSeedFnvBasis) : h_(basis) {}
  constexpr void add_byte(unsigned char byte) {
    h_ ^= byte;
    h_ *= kFnv1aPrime;
  }
  constexpr void add(std::string_view bytes) {
    for (const char c : bytes) add_byte(static_cast<unsigned char>(c));
  }
  // A double's bit pattern, least significant byte first: the same on every host.
  constexpr void add(double value) {
    const auto bits = std::bit_cast<std::uint64_t>(value);
    for (int k = 0; k < 8; ++k) add_byte(static_cast<unsigned char>((bits >> (8 * k)) & 0xffu));
  }
  constexpr std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_;
};

constexpr std::uint64_t fnv1a(std::string_view bytes, std::uint64_t basis = kSeedFnvBasis) {
  Fnv1a h(basis);
  h.add(bytes);
  return h.value();
}

}  // namespace gaitcoach::robot
