#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "reports/uses.hpp"

namespace gaitcoach::reports {

// A small HTTP server of our own for a live picture: it listens on 127.0.0.1 only and serves
//   GET /             `page_html`
//   GET /stream.mjpg  multipart/x-mixed-replace; boundary=frame: every newly published picture
//                     as one JPEG part, at most max_fps a second
//   GET /frame.jpg    the newest picture once
// Anything else is a 404. A thread accepts connections and one thread a client serves it; a
// client that does not take a part within a second is dropped; 8 clients at most. Nothing is served
// until the first picture is published (a stream waits for it, /frame.jpg answers 503).
class MjpegServer {
 public:
  // port 0 takes any free port (port() says which). Throws InputError naming the port when it
  // cannot be bound (in use, not allowed).
  MjpegServer(int port, std::string page_html, double max_fps = 20.0);
  ~MjpegServer();
  MjpegServer(const MjpegServer&) = delete;
  MjpegServer& operator=(const MjpegServer&) = delete;

  int port() const { return port_; }
  // Encodes `image` (8-bit BGR or grey) as JPEG; clients get it as their next part.
  void publish(const cv::Mat& image);
  long published() const;  // pictures published so far
  int clients() const;     // streaming clients now

 private:
  void accept_loop();
  void serve(int fd);
  bool wait_for_picture(std::uint64_t seen, std::shared_ptr<const std::string>& jpeg,
                        std::uint64_t& sequence);

  int port_ = 0;
  int listen_fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
  std::string page_;
  double min_interval_s_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::shared_ptr<const std::string> jpeg_;
  std::uint64_t sequence_ = 0;
  int streaming_ = 0;
  std::atomic<bool> stop_{false};
  struct Client {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  std::list<Client> clients_;  // the accept thread's alone
  std::thread accept_thread_;
};

}  // namespace gaitcoach::reports
