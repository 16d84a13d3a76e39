#pragma once

#include <Eigen/Core>
#include <random>

#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

struct Push {
  double start_s = 0.0;
  double duration_s = 0.0;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  // world frame, horizontal
};

// Source 6 of the uncertainty model: pushes on the torso at random times, drawn as the
// simulated time reaches them (so the schedule needs no horizon). The gap from the end of one
// push to the start of the next is exponential with mean `mean_interval_s`.
class PushSchedule {
 public:
  // force_scale multiplies config.force_n; 0 gives no pushes at all.
  PushSchedule(const PushConfig& config, double force_scale, std::mt19937_64 rng);

  // The force at simulated time t_s. Calls must come with t_s not decreasing.
  Eigen::Vector3d force_at(double t_s);
  // The push in progress or next to come at the last force_at() time.
  const Push& current() const { return next_; }
  int pushes_started() const { return started_; }

 private:
  void draw_after(double end_s);
  PushConfig config_;
  double force_scale_ = 0.0;
  std::mt19937_64 rng_;
  Push next_;
  int started_ = 0;
  bool counted_ = false;
};

}  // namespace gaitcoach::sim
