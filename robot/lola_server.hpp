#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <utility>

#include "robot/lola_protocol.hpp"
#include "robot/robot_interface.hpp"
#include "robot/unix_socket.hpp"

namespace gaitcoach::robot {

struct LolaServerOptions {
  std::filesystem::path socket_path = "/tmp/robocup";
  // true: the wrapped robot advances one cycle per answer, as fast as the client answers, and
  // the run is deterministic. false: real-time cycles of cycle_s; a client that has not answered
  // by the end of a cycle gets its last command repeated, as the real robot keeps its actuators.
  bool lockstep = false;
  double cycle_s = kLolaCycleS;
  // Sent in every sensor message; must make it 896 bytes (20-character ids, 5-character versions).
  LolaRobotConfig robot_config{};
  // Until the client's first answer the robot holds the first frame's measured positions at this
  // stiffness.
  double hold_stiffness = 1.0;
  // Where undecodable answers are reported, once per kind and key; empty means stderr.
  std::function<void(const std::string&)> log;
};

enum class LolaServeEnd : std::uint8_t { kClientLeft, kStopped, kCycleLimit };

struct LolaServeSummary {
  LolaServeEnd end = LolaServeEnd::kClientLeft;
  std::uint64_t cycles = 0;             // sensor messages sent
  std::uint64_t answers = 0;            // cycles whose command came from a fresh good answer
  std::uint64_t repeated_commands = 0;  // cycles that got the last command again (late, bad)
  std::uint64_t malformed_answers = 0;
};

// Serves any RobotInterface (the simulation, a fake) over LoLA's socket and byte format, so the
// same LolaClient drives it as drives the real Nao. Each cycle: read a frame from the robot,
// send it as an 896-byte sensor message, receive the client's actuator message, write it to the
// robot. The sensor message's Stiffness is the last commanded stiffness; values a SensorFrame
// lacks are sent as 0.
class LolaServer {
 public:
  // Listens on the socket path; InputError when the path is taken or the RobotConfig cannot
  // make an 896-byte message.
  LolaServer(RobotInterface& robot, LolaServerOptions options);
  // Closes the socket and removes its file. Call stop() and let serve() return first.
  ~LolaServer();
  LolaServer(const LolaServer&) = delete;
  LolaServer& operator=(const LolaServer&) = delete;

  // Accepts one client and runs cycles until it leaves, stop() is called, or max_cycles sensor
  // messages have been sent (0: no limit). May be called again for the next client.
  LolaServeSummary serve(std::uint64_t max_cycles = 0);
  // From any thread: serve() returns as soon as it notices, and any later serve() at once.
  void stop();
  const std::filesystem::path& socket_path() const { return options_.socket_path; }

 private:
  enum class Wait { kReady, kClosed, kStopped, kTimeout };
  Wait wait_for(int fd, short events, const struct timespec* timeout);
  Wait send_all(int fd, std::span<const std::uint8_t> bytes);
  Wait receive_into(int fd, LolaActuatorStream& stream);
  void log_once(const LolaDecodeError& error);

  RobotInterface& robot_;
  LolaServerOptions options_;
  UniqueFd listen_fd_;
  WakePipe wake_;
  std::atomic<bool> stop_{false};
  std::set<std::pair<LolaErrorKind, std::string>> logged_;
};

}  // namespace gaitcoach::robot
