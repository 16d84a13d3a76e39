#include "robot/lola_leds.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace gaitcoach::robot {
namespace {

// Red, green, blue.
std::array<float, 3> colour(LolaLedState state) {
  switch (state) {
    case LolaLedState::kIdle:
      return {0.0f, 0.0f, 1.0f};
    case LolaLedState::kWalking:
      return {0.0f, 1.0f, 0.0f};
    case LolaLedState::kSafe:
      return {1.0f, 0.0f, 0.0f};
  }
  return {1.0f, 0.0f, 0.0f};
}

}  // namespace

LolaLeds lola_leds(LolaLedState state, double battery_charge) {
  const std::array<float, 3> rgb = colour(state);
  LolaLeds leds;
  leds.chest = rgb;
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < 8; ++i) {
      leds.l_eye[c * 8 + i] = rgb[c];
      leds.r_eye[c * 8 + i] = rgb[c];
    }
  }
  // NaN reads as empty: an unknown charge must not look full.
  const double charge = std::isnan(battery_charge) ? 0.0 : std::clamp(battery_charge, 0.0, 1.0);
  const auto lit = static_cast<std::size_t>(std::ceil(charge * 10.0 - 1e-9));
  for (std::size_t i = 0; i < leds.l_ear.size(); ++i) {
    leds.l_ear[i] = i < lit ? 1.0f : 0.0f;
    leds.r_ear[i] = i < lit ? 1.0f : 0.0f;
  }
  return leds;
}

}  // namespace gaitcoach::robot
