#include "controller/runtime/safety_leds.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

LolaLedState lola_led_state(SafetyState state, SafetyReason fault) {
  // A fault stays red through the ramp-down: the people around the robot must see that it did
  // not stop because it was asked to.
  if (fault != SafetyReason::kNone) return LolaLedState::kSafe;
  switch (state) {
    case SafetyState::kRampingUp:
    case SafetyState::kActive:
      return LolaLedState::kWalking;
    case SafetyState::kSafe:
      return LolaLedState::kSafe;
    case SafetyState::kRampingDown:
    case SafetyState::kStopped:
      return LolaLedState::kIdle;
  }
  return LolaLedState::kSafe;
}

}  // namespace gaitcoach::controller
