#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "controller/cli/uses.hpp"
#include "reports/filmstrip.hpp"
#include "reports/mjpeg_server.hpp"
#include "robot/model.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {

// What a person teaching the simulated robot looks at: the film's side and front views of the
// robot as it is now, served as a Motion-JPEG stream on 127.0.0.1:PORT (MjpegServer). The
// control loop offers the robot every cycle; about every 1/20 s of wall time its link poses are
// taken (cheap) and handed to a thread of the view's own, which renders and publishes them, so
// the drawing never slows the control cycle. While the renderer is busy, offers are skipped.
class LiveView {
 public:
  // Throws InputError when the port cannot be listened on.
  LiveView(int port, const RobotModel& model,
           film::FrameStyle style = {240, 280, 400.0, 0.2, 0.28, 1});
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  int port() const { return server_.port(); }
  // A new run starts from here: the distance is counted from this robot's torso.
  void start_run(const SimulatedRobot& robot);
  void offer(const SimulatedRobot& robot);
  long rendered() const { return server_.published(); }

 private:
  void render_loop();

  const RobotModel& model_;
  film::FrameStyle style_;
  MjpegServer server_;
  std::chrono::steady_clock::time_point last_offer_{};
  double start_x_m_ = 0.0;
  long cycle_ = 0;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<film::Frame> pending_;
  bool busy_ = false;
  bool stop_ = false;
  std::thread renderer_;
};

// A simulated robot shown in a LiveView after each read(); everything else passes through.
class ViewedRobot : public ObservedRobot {
 public:
  ViewedRobot(std::unique_ptr<SimulatedRobot> sim, LiveView& view)
      : sim_(std::move(sim)), view_(view) {
    view_.start_run(*sim_);
  }
  SensorFrame read() override {
    SensorFrame f = sim_->read();
    view_.offer(*sim_);
    return f;
  }
  void write(const JointCommand& command) override { sim_->write(command); }
  double cycle_s() const override { return sim_->cycle_s(); }
  Observation observe() const override { return sim_->observe(); }

 private:
  std::unique_ptr<SimulatedRobot> sim_;
  LiveView& view_;
};

}  // namespace gaitcoach::cli
