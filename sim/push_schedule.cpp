#include "sim/push_schedule.hpp"
#include "sim/uses.hpp"

#include <cmath>

namespace gaitcoach::sim {

PushSchedule::PushSchedule(const PushConfig& config, double force_scale, std::mt19937_64 rng)
    : config_(config), force_scale_(force_scale), rng_(std::move(rng)) {
  draw_after(0.0);
}

void PushSchedule::draw_after(double end_s) {
  std::exponential_distribution<double> gap(1.0 / config_.mean_interval_s);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  next_.start_s = end_s + gap(rng_);
  next_.duration_s = config_.duration_s;
  const double heading_rad = 2.0 * M_PI * unit(rng_);
  const double magnitude_n = force_scale_ * config_.force_n * (0.5 + 0.5 * unit(rng_));
  next_.force_n = Eigen::Vector3d(std::cos(heading_rad), std::sin(heading_rad), 0.0) * magnitude_n;
  counted_ = false;
}

Eigen::Vector3d PushSchedule::force_at(double t_s) {
  if (force_scale_ <= 0) return Eigen::Vector3d::Zero();
  while (t_s >= next_.start_s + next_.duration_s) draw_after(next_.start_s + next_.duration_s);
  if (t_s < next_.start_s) return Eigen::Vector3d::Zero();
  if (!counted_) {
    ++started_;
    counted_ = true;
  }
  return next_.force_n;
}

}  // namespace gaitcoach::sim
