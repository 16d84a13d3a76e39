#pragma once

#include <cstdint>

#include "robot/lola_protocol.hpp"

namespace gaitcoach::robot {

// What the robot's LEDs tell the people around it. Eyes and chest: blue idle, green walking, red
// in the safe state. Ears: the battery charge, one of ten segments per tenth.
enum class LolaLedState : std::uint8_t { kIdle, kWalking, kSafe };

LolaLeds lola_leds(LolaLedState state, double battery_charge);

}  // namespace gaitcoach::robot
