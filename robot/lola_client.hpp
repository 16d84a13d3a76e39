#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "robot/lola_deadline.hpp"
#include "robot/lola_leds.hpp"
#include "robot/lola_protocol.hpp"
#include "robot/robot_interface.hpp"
#include "robot/unix_socket.hpp"

namespace gaitcoach::robot {

struct LolaClientOptions {
  std::filesystem::path socket_path = "/tmp/robocup";
  // read() waits this long for a sensor message before it calls the stream lost (about 8
  // LoLA cycles).
  double read_timeout_s = 0.1;
  // Below this charge (0..1) read() reports kBatteryCritical, leaving time to sit down.
  double battery_critical_charge = 0.1;
  // Where decode errors go, once per kind and key; empty means stderr.
  std::function<void(const std::string&)> log;
};

struct LolaClientStats {
  std::uint64_t messages = 0;        // sensor messages received, good or bad
  std::uint64_t malformed = 0;       // of which could not be decoded
  std::uint64_t commands_sent = 0;   // controller writes sent as answers
  std::uint64_t fallbacks_sent = 0;  // cycles the client answered itself (controller late)
  std::uint64_t unsent_writes = 0;   // writes that found every message answered already
  std::uint64_t frames_skipped = 0;  // messages read() never returned: a newer one was there
  std::uint64_t lost_reads = 0;      // read() calls that timed out or found the robot gone
  bool connected = true;
};

// The real Nao V6 behind LoLA, as a RobotInterface. A background thread reads the socket,
// reassembles 896-byte sensor messages, and keeps the robot's cycle fed (LolaAnswerDeadline):
// when the next sensor message arrives and the controller has not written, it answers with the
// fallback command: the last command written (the safety layer's output), or, before the first
// write, one that holds the measured positions at the measured stiffness. write() never blocks.
//
// read() returns the newest message not yet returned, waiting up to read_timeout_s for one;
// time_s counts LoLA cycles since connecting (12 ms each). A stream that stops or closes gives
// kLost, an undecodable message kMalformed (both carry the last good readings), a charge below
// battery_critical_charge kBatteryCritical.
class LolaClient final : public RobotInterface {
 public:
  // Connects to the socket; InputError when nobody listens there.
  explicit LolaClient(LolaClientOptions options = {});
  ~LolaClient() override;
  LolaClient(const LolaClient&) = delete;
  LolaClient& operator=(const LolaClient&) = delete;

  SensorFrame read() override;
  void write(const JointCommand& command) override;
  double cycle_s() const override { return kLolaCycleS; }

  // Shown on eyes and chest from the next actuator message on, fallbacks included.
  void set_led_state(LolaLedState state) { led_state_.store(state); }
  LolaClientStats stats() const;

 private:
  void io_loop();
  void on_message_locked(LolaDecoded<LolaSensorMessage> decoded);  // mutex_ held
  void log_once(const LolaDecodeError& error);
  void log_line(const std::string& line);
  void send_locked(const JointCommand& command);
  void flush_locked();
  JointCommand fallback_locked() const;

  LolaClientOptions options_;
  UniqueFd fd_;
  WakePipe wake_;
  std::atomic<bool> stop_{false};
  std::atomic<LolaLedState> led_state_{LolaLedState::kIdle};

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  LolaAnswerDeadline deadline_;
  std::optional<JointCommand> last_command_;
  std::optional<LolaSensorMessage> last_good_message_;
  SensorFrame last_good_frame_;
  SensorFrame latest_frame_;
  std::uint64_t received_ = 0;
  std::uint64_t delivered_ = 0;
  bool closed_ = false;
  std::vector<std::uint8_t> outbox_;
  LolaClientStats stats_;
  std::set<std::pair<LolaErrorKind, std::string>> logged_;
  bool lost_logged_ = false;
  bool malformed_unread_ = false;  // a malformed message arrived since the last read()

  std::thread io_thread_;  // last: starts once everything above exists
};

}  // namespace gaitcoach::robot
