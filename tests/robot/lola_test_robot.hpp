#pragma once

#include <gtest/gtest.h>
#include <poll.h>

#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <vector>

#include "robot/lola_protocol.hpp"
#include "robot/unix_socket.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// The robot's end of a LoLA socket, driven by hand: the test decides what is sent when. Waits
// have a generous watchdog so that a bug fails the test instead of hanging it.
class HandRobot {
 public:
  explicit HandRobot(const std::filesystem::path& path) : listen_(listen_unix_socket(path)) {}

  bool accept() {
    pollfd p{listen_.get(), POLLIN, 0};
    if (::poll(&p, 1, kWatchdogMs) <= 0) return false;
    conn_ = accept_unix_socket(listen_.get());
    return conn_.valid();
  }

  void send(std::span<const std::uint8_t> bytes) {
    while (!bytes.empty()) {
      std::size_t sent = 0;
      const IoResult r = send_some(conn_.get(), bytes, &sent);
      bytes = bytes.subspan(sent);
      if (r == IoResult::kClosed) {
        ADD_FAILURE() << "client closed";
        return;
      }
      if (r == IoResult::kWouldBlock) {
        pollfd p{conn_.get(), POLLOUT, 0};
        ::poll(&p, 1, kWatchdogMs);
      }
    }
  }

  // The next actuator message the client sent; nullopt (and a failure) on timeout.
  std::optional<LolaActuatorMessage> answer() {
    for (;;) {
      if (auto d = stream_.next()) {
        EXPECT_TRUE(d->ok()) << d->error.message;
        return d->message;
      }
      pollfd p{conn_.get(), POLLIN, 0};
      if (::poll(&p, 1, kWatchdogMs) <= 0) {
        ADD_FAILURE() << "no answer from the client";
        return std::nullopt;
      }
      std::array<std::uint8_t, 4096> chunk{};
      std::size_t n = 0;
      if (receive_some(conn_.get(), chunk, &n) == IoResult::kClosed && n == 0) {
        ADD_FAILURE() << "client closed";
        return std::nullopt;
      }
      stream_.append(std::span(chunk).first(n));
    }
  }

  void close() { conn_.reset(); }

 private:
  static constexpr int kWatchdogMs = 5000;
  UniqueFd listen_;
  UniqueFd conn_;
  LolaActuatorStream stream_;
};

}  // namespace gaitcoach::testing
