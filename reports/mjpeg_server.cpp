#include "reports/mjpeg_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {
namespace {

constexpr int kMaxClients = 8;
constexpr int kJpegQuality = 80;

bool send_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool send_all(int fd, const std::string& s) {
  return send_all(fd, s.data(), s.size());
}

std::string response_head(const std::string& status, const std::string& type, std::size_t size) {
  return "HTTP/1.0 " + status + "\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(size) +
         "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
}

// The request line's path, from what the client sent until its blank line (or the first 4 kB,
// or a second without more).
std::string request_path(int fd) {
  std::string request;
  char buffer[1024];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 4096) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 1000) <= 0) break;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    request.append(buffer, static_cast<std::size_t>(n));
  }
  if (request.rfind("GET ", 0) != 0) return "";
  const std::size_t end = request.find(' ', 4);
  std::string path = request.substr(4, end == std::string::npos ? std::string::npos : end - 4);
  if (const std::size_t q = path.find('?'); q != std::string::npos) path.resize(q);
  return path;
}

}  // namespace

MjpegServer::MjpegServer(int port, std::string page_html, double max_fps)
    : page_(std::move(page_html)), min_interval_s_(max_fps > 0 ? 1.0 / max_fps : 0.0) {
  if (port < 0 || port > 65535) {
    throw InputError("view: port " + std::to_string(port) + " is not a TCP port (0-65535)");
  }
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw InputError(std::string("view: no socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) < 0 ||
      ::listen(listen_fd_, kMaxClients) < 0) {
    const int err = errno;
    ::close(listen_fd_);
    throw InputError("view: cannot listen on 127.0.0.1:" + std::to_string(port) + " (" +
                     std::strerror(err) + ")");
  }
  socklen_t length = sizeof address;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  port_ = ntohs(address.sin_port);
  if (::pipe2(wake_pipe_, O_CLOEXEC) < 0) {
    ::close(listen_fd_);
    throw InputError(std::string("view: no pipe: ") + std::strerror(errno));
  }
  accept_thread_ = std::thread([this] { accept_loop(); });
}

MjpegServer::~MjpegServer() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
  }
  changed_.notify_all();
  const char byte = 0;
  [[maybe_unused]] const ssize_t n = ::write(wake_pipe_[1], &byte, 1);
  accept_thread_.join();
  for (auto& c : clients_) c.thread.join();
  ::close(listen_fd_);
  ::close(wake_pipe_[0]);
  ::close(wake_pipe_[1]);
}

void MjpegServer::publish(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
  auto jpeg = std::make_shared<const std::string>(bytes.begin(), bytes.end());
  {
    std::lock_guard lock(mutex_);
    jpeg_ = std::move(jpeg);
    ++sequence_;
  }
  changed_.notify_all();
}

long MjpegServer::published() const {
  std::lock_guard lock(mutex_);
  return static_cast<long>(sequence_);
}

int MjpegServer::clients() const {
  std::lock_guard lock(mutex_);
  return streaming_;
}

void MjpegServer::accept_loop() {
  while (!stop_.load()) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0 && errno != EINTR) return;
    if (stop_.load()) return;
    if (!(fds[0].revents & POLLIN)) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    timeval timeout{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    // The threads of clients that are gone are joined before another is taken.
    for (auto it = clients_.begin(); it != clients_.end();) {
      if (it->done->load()) {
        it->thread.join();
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
    if (static_cast<int>(clients_.size()) >= kMaxClients) {
      ::close(fd);
      continue;
    }
    auto done = std::make_shared<std::atomic<bool>>(false);
    clients_.push_back({std::thread([this, fd, done] {
                          serve(fd);
                          done->store(true);
                        }),
                        done});
  }
}

bool MjpegServer::wait_for_picture(std::uint64_t seen, std::shared_ptr<const std::string>& jpeg,
                                   std::uint64_t& sequence) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return stop_.load() || sequence_ > seen; });
  if (stop_.load()) return false;
  jpeg = jpeg_;
  sequence = sequence_;
  return true;
}

void MjpegServer::serve(int fd) {
  const std::string path = request_path(fd);
  if (path == "/" || path == "/index.html") {
    send_all(fd, response_head("200 OK", "text/html; charset=utf-8", page_.size()) + page_);
  } else if (path == "/frame.jpg") {
    std::shared_ptr<const std::string> jpeg;
    {
      std::lock_guard lock(mutex_);
      jpeg = jpeg_;
    }
    if (jpeg) {
      send_all(fd, response_head("200 OK", "image/jpeg", jpeg->size()) + *jpeg);
    } else {
      const std::string body = "no picture yet\n";
      send_all(fd, response_head("503 Service Unavailable", "text/plain", body.size()) + body);
    }
  } else if (path == "/stream.mjpg") {
    {
      std::lock_guard lock(mutex_);
      ++streaming_;
    }
    bool ok = send_all(fd,
                       "HTTP/1.0 200 OK\r\nContent-Type: multipart/x-mixed-replace; "
                       "boundary=frame\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n");
    std::uint64_t seen = 0;
    auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
    while (ok) {
      std::shared_ptr<const std::string> jpeg;
      if (!wait_for_picture(seen, jpeg, seen)) break;
      std::this_thread::sleep_until(last + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               std::chrono::duration<double>(min_interval_s_)));
      last = std::chrono::steady_clock::now();
      ok = send_all(fd, "--frame\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                            std::to_string(jpeg->size()) + "\r\n\r\n") &&
           send_all(fd, *jpeg) && send_all(fd, "\r\n");
    }
    std::lock_guard lock(mutex_);
    --streaming_;
  } else {
    const std::string body = "not found\n";
    send_all(fd, response_head("404 Not Found", "text/plain", body.size()) + body);
  }
  ::shutdown(fd, SHUT_RDWR);
  ::close(fd);
}

}  // namespace gaitcoach::reports
