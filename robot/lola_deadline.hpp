#pragma once

#include <cstdint>

namespace gaitcoach::robot {

// When the answer to a LoLA sensor message is due. The robot sends one sensor message per cycle
// and expects one actuator message back; nothing public says what it does with a late one, so
// the client must never leave a cycle unanswered. The policy: the answer to message N is due
// when message N+1 arrives. If the controller has not written by then, the client answers N with
// its fallback command itself, and the controller's next write answers N+1. Every sensor message
// thus gets exactly one answer, whether the controller keeps up, lags, or stops.
class LolaAnswerDeadline {
 public:
  // A sensor message arrived. True when the previous one is still unanswered: send the fallback
  // for it now.
  bool message_arrived() {
    const bool late = pending_;
    pending_ = true;
    if (late) ++fallbacks_;
    return late;
  }

  // The controller wrote a command. True when a message is waiting for it: send it. False when
  // every message is answered already (the fallback went first); the command is then kept as
  // the next fallback but not sent, so that answers stay one per message.
  bool command_written() {
    if (!pending_) {
      ++unsent_writes_;
      return false;
    }
    pending_ = false;
    return true;
  }

  bool pending() const { return pending_; }
  std::uint64_t fallbacks() const { return fallbacks_; }
  std::uint64_t unsent_writes() const { return unsent_writes_; }

 private:
  bool pending_ = false;
  std::uint64_t fallbacks_ = 0;
  std::uint64_t unsent_writes_ = 0;
};

}  // namespace gaitcoach::robot
