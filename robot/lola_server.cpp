#include "robot/lola_server.hpp"

#include <poll.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <optional>

#include "robot/error.hpp"
#include "robot/lola_convert.hpp"

namespace gaitcoach::robot {
namespace {

using Clock = std::chrono::steady_clock;

timespec until(Clock::time_point deadline) {
  const auto left = std::max(Clock::duration::zero(), deadline - Clock::now());
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
  return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
}

}  // namespace

LolaServer::LolaServer(RobotInterface& robot, LolaServerOptions options)
    : robot_(robot), options_(std::move(options)) {
  if (!(options_.cycle_s > 0.0) || !std::isfinite(options_.cycle_s)) {
    throw InputError("LoLA server cycle_s must be a positive number of seconds.");
  }
  // Fails now, with the reason, rather than in the first cycle.
  LolaSensorMessage probe;
  probe.robot_config = options_.robot_config;
  encode_lola_sensor_message(probe);
  listen_fd_ = listen_unix_socket(options_.socket_path);
}

LolaServer::~LolaServer() {
  listen_fd_.reset();
  ::unlink(options_.socket_path.c_str());
}

void LolaServer::stop() {
  stop_.store(true);
  wake_.notify();
}

LolaServer::Wait LolaServer::wait_for(int fd, short events, const timespec* timeout) {
  for (;;) {
    if (stop_.load()) return Wait::kStopped;
    std::array<pollfd, 2> fds{{{fd, events, 0}, {wake_.fd(), POLLIN, 0}}};
    const int n = ::ppoll(fds.data(), fds.size(), timeout, nullptr);
    if (n < 0) continue;
    if (fds[1].revents != 0) wake_.drain();
    if (stop_.load()) return Wait::kStopped;
    if (n == 0) return Wait::kTimeout;
    if ((fds[0].revents & (events | POLLHUP | POLLERR)) != 0) return Wait::kReady;
  }
}

LolaServer::Wait LolaServer::send_all(int fd, std::span<const std::uint8_t> bytes) {
  while (!bytes.empty()) {
    std::size_t sent = 0;
    const IoResult result = send_some(fd, bytes, &sent);
    bytes = bytes.subspan(sent);
    if (result == IoResult::kClosed) return Wait::kClosed;
    if (result == IoResult::kWouldBlock) {
      const Wait w = wait_for(fd, POLLOUT, nullptr);
      if (w != Wait::kReady) return w;
    }
  }
  return Wait::kReady;
}

LolaServer::Wait LolaServer::receive_into(int fd, LolaActuatorStream& stream) {
  std::array<std::uint8_t, 4096> chunk{};
  for (;;) {
    std::size_t received = 0;
    const IoResult result = receive_some(fd, chunk, &received);
    stream.append(std::span(chunk).first(received));
    if (result == IoResult::kWouldBlock) return Wait::kReady;
    if (result == IoResult::kClosed) return Wait::kClosed;
  }
}

void LolaServer::log_once(const LolaDecodeError& error) {
  if (!logged_.insert({error.kind, error.key}).second) return;
  const std::string line =
      "lola server: " + error.message + " (further errors of this kind are not shown)";
  if (options_.log) {
    options_.log(line);
  } else {
    std::cerr << line << '\n';
  }
}

LolaServeSummary LolaServer::serve(std::uint64_t max_cycles) {
  LolaServeSummary summary;
  UniqueFd client;
  while (!client.valid()) {
    const Wait w = wait_for(listen_fd_.get(), POLLIN, nullptr);
    if (w == Wait::kStopped) {
      summary.end = LolaServeEnd::kStopped;
      return summary;
    }
    client = accept_unix_socket(listen_fd_.get());
  }

  LolaActuatorStream answers;
  std::optional<JointCommand> last;
  bool client_gone = false;
  const auto cycle =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.cycle_s));
  Clock::time_point tick = Clock::now();

  // Takes every complete answer in the stream; the newest good one wins.
  const auto take_answers = [&](std::optional<JointCommand>& newest, bool* any) {
    while (auto decoded = answers.next()) {
      *any = true;
      if (decoded->ok()) {
        newest = command_from_lola(*decoded->message);
      } else {
        ++summary.malformed_answers;
        log_once(decoded->error);
      }
    }
  };
  const auto ended = [&](Wait w) {
    summary.end = w == Wait::kStopped ? LolaServeEnd::kStopped : LolaServeEnd::kClientLeft;
    return summary;
  };

  for (;;) {
    if (max_cycles != 0 && summary.cycles >= max_cycles) {
      summary.end = LolaServeEnd::kCycleLimit;
      return summary;
    }
    if (stop_.load()) return ended(Wait::kStopped);
    const SensorFrame frame = robot_.read();
    if (!last) {
      JointCommand hold;
      hold.position_rad = frame.joint_position_rad;
      hold.stiffness.fill(options_.hold_stiffness);
      last = hold;
    }
    const auto bytes = encode_lola_sensor_message(
        lola_sensor_from_frame(frame, last->stiffness, options_.robot_config));
    if (const Wait w = send_all(client.get(), bytes); w != Wait::kReady) return ended(w);
    ++summary.cycles;

    std::optional<JointCommand> newest;
    bool any = false;
    if (options_.lockstep) {
      // One answer, good or bad, per message: waiting past a bad one would deadlock with a
      // client that waits for the next frame.
      take_answers(newest, &any);
      while (!any && !client_gone) {
        const Wait w = wait_for(client.get(), POLLIN, nullptr);
        if (w != Wait::kReady) return ended(w);
        client_gone = receive_into(client.get(), answers) == Wait::kClosed;
        take_answers(newest, &any);
      }
      if (!any) return ended(Wait::kClosed);
    } else {
      tick += cycle;
      // Behind schedule (a slow robot): restart the clock rather than rush to catch up.
      if (tick < Clock::now()) tick = Clock::now() + cycle;
      while (!client_gone) {
        const timespec left = until(tick);
        const Wait w = wait_for(client.get(), POLLIN, &left);
        if (w == Wait::kStopped) return ended(w);
        if (w == Wait::kTimeout) break;
        client_gone = receive_into(client.get(), answers) == Wait::kClosed;
        take_answers(newest, &any);
      }
      if (client_gone && !any) return ended(Wait::kClosed);
    }
    if (newest) {
      ++summary.answers;
      last = newest;
    } else {
      ++summary.repeated_commands;
    }
    robot_.write(*last);
  }
}

}  // namespace gaitcoach::robot
