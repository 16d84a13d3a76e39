#include "controller/cli/live_view.hpp"

#include "controller/cli/trial_film.hpp"
#include "controller/cli/uses.hpp"

namespace gaitcoach::cli {
namespace {

constexpr auto kFrameInterval = std::chrono::milliseconds(50);  // about 20 pictures a second

const char* const kPage = R"(<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>gaitcoach: the robot being taught</title>
<style>body{font-family:sans-serif;background:#eee;margin:1em}img{border:1px solid #999}</style>
</head>
<body>
<h1>gaitcoach demonstrate</h1>
<p>The simulated Nao as the teacher corrects it: the side view (left) and the front view
(right), about 20 pictures a second.</p>
<img id="view" src="/stream.mjpg" alt="side and front views of the simulated Nao">
</body>
</html>
)";

}  // namespace

LiveView::LiveView(int port, const RobotModel& model, film::FrameStyle style)
    : model_(model), style_(style), server_(port, kPage), renderer_([this] { render_loop(); }) {}

LiveView::~LiveView() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  renderer_.join();
}

void LiveView::start_run(const SimulatedRobot& robot) {
  start_x_m_ = robot.observe().torso_position_m.x();
  cycle_ = 0;
  last_offer_ = {};
}

void LiveView::offer(const SimulatedRobot& robot) {
  const long cycle = cycle_++;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_offer_ < kFrameInterval) return;
  {
    std::lock_guard lock(mutex_);
    if (busy_ || pending_) return;
  }
  last_offer_ = now;
  film::Frame f;
  f.cycle = cycle;
  const Observation o = robot.observe();
  f.time_s = o.time_s;
  f.torso_m = o.torso_position_m;
  f.distance_cm = 100.0 * (o.torso_position_m.x() - start_x_m_);
  f.fallen = o.fallen;
  std::vector<std::pair<std::string, Eigen::Isometry3d>> poses;
  for (const auto& b : robot.body_poses()) poses.emplace_back(b.link, b.pose);
  f.shapes = robot_shapes(model_, poses);
  {
    std::lock_guard lock(mutex_);
    pending_ = std::move(f);
  }
  wake_.notify_all();
}

void LiveView::render_loop() {
  while (true) {
    film::Frame f;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_; });
      if (stop_) return;
      f = std::move(*pending_);
      pending_.reset();
      busy_ = true;
    }
    server_.publish(film::frame_image(f, style_));
    std::lock_guard lock(mutex_);
    busy_ = false;
  }
}

}  // namespace gaitcoach::cli
