#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>

namespace gaitcoach::robot {

// An owned file descriptor, closed on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void reset();

 private:
  int fd_ = -1;
};

// Unix-domain stream sockets, non-blocking. Errors (path too long, nobody listening, path in
// use) are InputErrors naming the path.
UniqueFd connect_unix_socket(const std::filesystem::path& path);
// A socket file left by a dead server is replaced; a live one, or any other file, is an error.
UniqueFd listen_unix_socket(const std::filesystem::path& path);
// An invalid fd when no client is waiting.
UniqueFd accept_unix_socket(int listen_fd);

// Wakes a thread blocked in poll() (stop requests, new bytes to send).
class WakePipe {
 public:
  WakePipe();
  void notify();
  void drain();
  int fd() const { return read_.get(); }

 private:
  UniqueFd read_;
  UniqueFd write_;
};

// What a non-blocking transfer did.
enum class IoResult { kDone, kWouldBlock, kClosed };

// Sends as much as the socket takes; `sent` says how much.
IoResult send_some(int fd, std::span<const std::uint8_t> bytes, std::size_t* sent);
// Receives what is there into `out`; `received` says how much.
IoResult receive_some(int fd, std::span<std::uint8_t> out, std::size_t* received);

}  // namespace gaitcoach::robot
