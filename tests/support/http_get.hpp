#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "tests/support/uses.hpp"

namespace gaitcoach::testing {

// A client of the loopback HTTP servers under test: sends GET `path` to 127.0.0.1:port and
// reads the answer until `enough` says so, the server closes, or `timeout_s` passes.
inline std::string http_get(int port, const std::string& path, std::size_t enough_bytes,
                            double timeout_s = 10.0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
    ::close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string answer;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buffer[65536];
  while (answer.size() < enough_bytes && std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return answer;
}

// The JPEG parts of a multipart/x-mixed-replace answer, found through the boundary its
// Content-Type names and each part's Content-Length.
inline std::vector<std::string> multipart_parts(const std::string& answer) {
  std::vector<std::string> parts;
  const std::string key = "boundary=";
  const std::size_t b = answer.find(key);
  if (b == std::string::npos) return parts;
  const std::size_t end = answer.find_first_of("\r\n;", b);
  const std::string boundary = "--" + answer.substr(b + key.size(), end - b - key.size());
  std::size_t pos = answer.find("\r\n\r\n");
  while (pos != std::string::npos) {
    pos = answer.find(boundary, pos);
    if (pos == std::string::npos) break;
    const std::size_t head_end = answer.find("\r\n\r\n", pos);
    if (head_end == std::string::npos) break;
    const std::string head = answer.substr(pos, head_end - pos);
    const std::size_t cl = head.find("Content-Length: ");
    if (cl == std::string::npos) break;
    const std::size_t length = std::stoul(head.substr(cl + 16));
    if (head_end + 4 + length > answer.size()) break;
    parts.push_back(answer.substr(head_end + 4, length));
    pos = head_end + 4 + length;
  }
  return parts;
}

}  // namespace gaitcoach::testing
