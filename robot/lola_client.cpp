#include "robot/lola_client.hpp"

#include <poll.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "robot/error.hpp"
#include "robot/lola_convert.hpp"

namespace gaitcoach::robot {

namespace {

const LolaClientOptions& checked(const LolaClientOptions& o) {
  if (!(o.read_timeout_s >= 0.0) || !std::isfinite(o.read_timeout_s)) {
    throw InputError("LoLA client read_timeout_s must be a finite number of seconds >= 0.");
  }
  if (!(o.battery_critical_charge >= 0.0 && o.battery_critical_charge <= 1.0)) {
    throw InputError("LoLA client battery_critical_charge must be a charge between 0 and 1.");
  }
  return o;
}

}  // namespace

LolaClient::LolaClient(LolaClientOptions options)
    : options_(checked(options)), fd_(connect_unix_socket(options_.socket_path)) {
  last_good_frame_.battery_charge = 0.0;
  io_thread_ = std::thread([this] { io_loop(); });
}

LolaClient::~LolaClient() {
  stop_.store(true);
  wake_.notify();
  io_thread_.join();
}

SensorFrame LolaClient::read() {
  std::unique_lock lock(mutex_);
  const auto timeout = std::chrono::duration<double>(options_.read_timeout_s);
  arrived_.wait_for(lock, timeout, [&] { return received_ > delivered_ || closed_; });
  if (received_ > delivered_) {
    stats_.frames_skipped += received_ - delivered_ - 1;
    delivered_ = received_;
    SensorFrame frame = latest_frame_;
    // A malformed message that a good one followed before this read is not skipped unseen.
    if (malformed_unread_) frame.status = FrameStatus::kMalformed;
    malformed_unread_ = false;
    return frame;
  }
  ++stats_.lost_reads;
  // Why the stream is lost, once: the run's last lines then say which it was.
  if (!lost_logged_) {
    lost_logged_ = true;
    char text[96];
    std::snprintf(text, sizeof text, "no sensor message for %.3f s (a stalled robot?)",
                  options_.read_timeout_s);
    log_line(closed_ ? std::string("lola client: the robot closed the socket")
                     : "lola client: " + std::string(text));
  }
  SensorFrame lost = last_good_frame_;
  lost.status = FrameStatus::kLost;
  return lost;
}

void LolaClient::write(const JointCommand& command) {
  std::lock_guard lock(mutex_);
  last_command_ = command;
  if (!deadline_.command_written()) return;
  ++stats_.commands_sent;
  send_locked(command);
}

LolaClientStats LolaClient::stats() const {
  std::lock_guard lock(mutex_);
  LolaClientStats s = stats_;
  s.fallbacks_sent = deadline_.fallbacks();
  s.unsent_writes = deadline_.unsent_writes();
  s.connected = !closed_;
  return s;
}

JointCommand LolaClient::fallback_locked() const {
  if (last_command_) return *last_command_;
  JointCommand hold;
  if (last_good_message_) {
    hold.position_rad = joints_from_lola(last_good_message_->position_rad);
    hold.stiffness = joints_from_lola(last_good_message_->stiffness);
  }
  return hold;
}

void LolaClient::send_locked(const JointCommand& command) {
  if (closed_) return;
  const LolaLeds leds = lola_leds(led_state_.load(), last_good_frame_.battery_charge);
  const auto bytes = encode_lola_actuator_message(lola_actuator_from_command(command, leds));
  outbox_.insert(outbox_.end(), bytes.begin(), bytes.end());
  flush_locked();
  // The I/O thread finishes what the socket did not take at once.
  if (!outbox_.empty()) wake_.notify();
}

void LolaClient::flush_locked() {
  if (outbox_.empty() || closed_) return;
  std::size_t sent = 0;
  const IoResult result = send_some(fd_.get(), outbox_, &sent);
  outbox_.erase(outbox_.begin(), outbox_.begin() + static_cast<std::ptrdiff_t>(sent));
  if (result == IoResult::kClosed) {
    closed_ = true;
    arrived_.notify_all();
  }
}

void LolaClient::log_line(const std::string& line) {
  if (options_.log) {
    options_.log(line);
  } else {
    std::cerr << line << '\n';
  }
}

void LolaClient::log_once(const LolaDecodeError& error) {
  if (!logged_.insert({error.kind, error.key}).second) return;
  log_line("lola client: " + error.message + " (further errors of this kind are not shown)");
}

void LolaClient::on_message_locked(LolaDecoded<LolaSensorMessage> decoded) {
  const double time_s = static_cast<double>(received_) * kLolaCycleS;
  ++received_;
  ++stats_.messages;
  // The fallback answers the previous message, so it uses what was measured then.
  if (deadline_.message_arrived()) send_locked(fallback_locked());
  if (decoded.ok()) {
    SensorFrame frame = sensor_frame_from_lola(*decoded.message, time_s);
    last_good_message_ = std::move(decoded.message);
    last_good_frame_ = frame;
    if (frame.battery_charge < options_.battery_critical_charge) {
      frame.status = FrameStatus::kBatteryCritical;
    }
    latest_frame_ = frame;
  } else {
    ++stats_.malformed;
    malformed_unread_ = true;
    log_once(decoded.error);
    latest_frame_ = last_good_frame_;
    latest_frame_.time_s = time_s;
    latest_frame_.status = FrameStatus::kMalformed;
  }
}

void LolaClient::io_loop() {
  LolaSensorStream stream;
  std::array<std::uint8_t, 4096> chunk{};
  while (!stop_.load()) {
    bool want_out = false;
    {
      std::lock_guard lock(mutex_);
      if (closed_) return;
      want_out = !outbox_.empty();
    }
    std::array<pollfd, 2> fds{
        {{fd_.get(), static_cast<short>(POLLIN | (want_out ? POLLOUT : 0)), 0},
         {wake_.fd(), POLLIN, 0}}};
    if (::poll(fds.data(), fds.size(), -1) < 0) continue;
    if (fds[1].revents != 0) wake_.drain();
    if (stop_.load()) return;
    if ((fds[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
      IoResult result = IoResult::kDone;
      while (result == IoResult::kDone) {
        std::size_t received = 0;
        result = receive_some(fd_.get(), chunk, &received);
        stream.append(std::span(chunk).first(received));
      }
      // Every message that arrived in one receive is taken in under one lock and announced once:
      // the controller then reads the newest of them, and the others count as frames skipped,
      // whatever the threads' timing (a burst of duplicates is not a run of fresh frames).
      {
        std::lock_guard lock(mutex_);
        bool any = false;
        while (auto decoded = stream.next()) {
          on_message_locked(std::move(*decoded));
          any = true;
        }
        if (any) arrived_.notify_all();
      }
      if (result == IoResult::kClosed) {
        std::lock_guard lock(mutex_);
        closed_ = true;
        arrived_.notify_all();
        return;
      }
    }
    if ((fds[0].revents & POLLOUT) != 0) {
      std::lock_guard lock(mutex_);
      flush_locked();
    }
  }
}

}  // namespace gaitcoach::robot
