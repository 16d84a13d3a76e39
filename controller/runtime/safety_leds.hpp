#pragma once

#include "controller/runtime/safety.hpp"
#include "controller/uses.hpp"
#include "robot/lola_leds.hpp"

namespace gaitcoach::controller {

// What the robot's eyes and chest say about the safety layer: green while the controller's
// commands are followed (ramping up or walking), red once a fault has been found (the safe state,
// and the ramp-down that follows it), blue for a requested stop without a fault.
LolaLedState lola_led_state(SafetyState state, SafetyReason fault);

}  // namespace gaitcoach::controller
