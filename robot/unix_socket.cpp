#include "robot/unix_socket.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "robot/error.hpp"

namespace gaitcoach::robot {
namespace {

std::string describe(const std::filesystem::path& path, const std::string& what) {
  return "LoLA socket " + path.string() + ": " + what + " (" + std::strerror(errno) + ").";
}

sockaddr_un address(const std::filesystem::path& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string text = path.string();
  if (text.empty() || text.size() >= sizeof(a.sun_path)) {
    throw InputError("LoLA socket path \"" + text + "\" must be 1 to " +
                     std::to_string(sizeof(a.sun_path) - 1) + " characters long.");
  }
  std::memcpy(a.sun_path, text.c_str(), text.size() + 1);
  return a;
}

UniqueFd stream_socket(const std::filesystem::path& path) {
  UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw InputError(describe(path, "cannot create a socket"));
  return fd;
}

// A non-blocking connect to a Unix socket completes or fails at once, except when the
// listener's backlog is full (EAGAIN); then wait for it briefly.
bool connect_now(int fd, const sockaddr_un& a) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0) return true;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EINPROGRESS) return false;
    pollfd p{fd, POLLOUT, 0};
    ::poll(&p, 1, 10);
    int error = 0;
    socklen_t length = sizeof(error);
    if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) == 0 && error == 0 &&
        (p.revents & POLLOUT)) {
      return true;
    }
  }
  errno = ETIMEDOUT;
  return false;
}

}  // namespace

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = other.release();
  }
  return *this;
}

int UniqueFd::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void UniqueFd::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

UniqueFd connect_unix_socket(const std::filesystem::path& path) {
  const sockaddr_un a = address(path);
  UniqueFd fd = stream_socket(path);
  if (!connect_now(fd.get(), a)) throw InputError(describe(path, "cannot connect"));
  return fd;
}

UniqueFd listen_unix_socket(const std::filesystem::path& path) {
  const sockaddr_un a = address(path);
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      errno = EEXIST;
      throw InputError(describe(path, "exists and is not a socket"));
    }
    UniqueFd probe = stream_socket(path);
    if (::connect(probe.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0 ||
        errno == EAGAIN) {
      errno = EADDRINUSE;
      throw InputError(describe(path, "another server is listening there"));
    }
    ::unlink(path.c_str());
  }
  UniqueFd fd = stream_socket(path);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    throw InputError(describe(path, "cannot bind"));
  }
  if (::listen(fd.get(), 1) != 0) {
    ::unlink(path.c_str());
    throw InputError(describe(path, "cannot listen"));
  }
  return fd;
}

UniqueFd accept_unix_socket(int listen_fd) {
  return UniqueFd(::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
}

WakePipe::WakePipe() {
  int fds[2];
  if (::pipe2(fds, O_NONBLOCK | O_CLOEXEC) != 0) {
    throw InputError(std::string("cannot create a wake-up pipe (") + std::strerror(errno) + ").");
  }
  read_ = UniqueFd(fds[0]);
  write_ = UniqueFd(fds[1]);
}

void WakePipe::notify() {
  const char byte = 1;
  // A full pipe already wakes the reader.
  [[maybe_unused]] const ssize_t n = ::write(write_.get(), &byte, 1);
}

void WakePipe::drain() {
  char bytes[64];
  while (::read(read_.get(), bytes, sizeof(bytes)) > 0) {
  }
}

IoResult send_some(int fd, std::span<const std::uint8_t> bytes, std::size_t* sent) {
  *sent = 0;
  while (*sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + *sent, bytes.size() - *sent, MSG_NOSIGNAL);
    if (n > 0) {
      *sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return IoResult::kWouldBlock;
    return IoResult::kClosed;
  }
  return IoResult::kDone;
}

IoResult receive_some(int fd, std::span<std::uint8_t> out, std::size_t* received) {
  *received = 0;
  for (;;) {
    const ssize_t n = ::recv(fd, out.data(), out.size(), 0);
    if (n > 0) {
      *received = static_cast<std::size_t>(n);
      return IoResult::kDone;
    }
    if (n == 0) return IoResult::kClosed;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoResult::kWouldBlock;
    return IoResult::kClosed;
  }
}

}  // namespace gaitcoach::robot
