#include "teacher_bot/seen_trial.hpp"

#include <algorithm>
#include <cmath>

#include "robot/error.hpp"

namespace gaitcoach {
namespace {

// The torso's up axis seen in the robot's heading frame: where it went down.
SeenFall seen_fall(const Observation& o) {
  const Eigen::Vector3d up = o.torso_orientation * Eigen::Vector3d::UnitZ();
  const double c = std::cos(o.torso_yaw_rad), s = std::sin(o.torso_yaw_rad);
  const double forward = c * up.x() + s * up.y();
  const double left = -s * up.x() + c * up.y();
  if (std::abs(forward) >= std::abs(left)) {
    return forward >= 0 ? SeenFall::kForward : SeenFall::kBackward;
  }
  return left >= 0 ? SeenFall::kLeft : SeenFall::kRight;
}

}  // namespace

std::string to_string(SeenFall fall) {
  switch (fall) {
    case SeenFall::kNone:
      return "none";
    case SeenFall::kForward:
      return "forward";
    case SeenFall::kBackward:
      return "backward";
    case SeenFall::kLeft:
      return "left";
    case SeenFall::kRight:
      return "right";
  }
  return "none";
}

double SeenExecution::median_distance_m() const {
  if (trials.empty()) throw InputError("advice: an execution needs at least one seen trial");
  std::vector<double> d;
  for (const auto& t : trials) d.push_back(t.distance_m);
  std::sort(d.begin(), d.end());
  const std::size_t n = d.size();
  return n % 2 == 1 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
}

TrialWatcher::TrialWatcher() : TrialWatcher(Options{}) {}

TrialWatcher::TrialWatcher(Options options) : options_(options) {
  if (!(options.trend_s > 0) || !(options.catch_touch_s >= 0) || !(options.drag_speed_mps > 0)) {
    throw InputError(
        "trial watcher: trend_s and drag_speed_mps must be positive, catch_touch_s non-negative");
  }
}

void TrialWatcher::see_foot(FootState& foot, bool contact, const Eigen::Vector3d& sole_m,
                            double time_s, double dt_s) {
  if (contact && !foot.contact) {
    foot.touch_start_s = time_s;
  } else if (!contact && foot.contact && time_s - foot.touch_start_s < options_.catch_touch_s) {
    ++trial_.stumbles;
  }
  if (contact && foot.contact && dt_s > 0) {
    const double speed_mps = (sole_m - foot.sole_m).head<2>().norm() / dt_s;
    if (speed_mps > options_.drag_speed_mps && !foot.dragging) ++trial_.stumbles;
    foot.dragging = speed_mps > options_.drag_speed_mps;
  } else {
    foot.dragging = false;
  }
  foot.contact = contact;
  foot.sole_m = sole_m;
}

void TrialWatcher::see(const Observation& seen) {
  if (trial_.fell) return;  // what happens on the floor says nothing about the walk
  if (!first_) {
    first_ = seen;
    last_time_s_ = seen.time_s;
    trend_y_m_ = seen.torso_position_m.y();
    trend_pitch_rad_ = seen.torso_pitch_rad;
    // Standing feet were put down before the watch began: not a catch.
    left_ = {seen.left_contact, false, -1e9, seen.left_sole_m};
    right_ = {seen.right_contact, false, -1e9, seen.right_sole_m};
    return;
  }
  const double dt_s = std::max(0.0, seen.time_s - last_time_s_);
  last_time_s_ = seen.time_s;
  trial_.distance_m = seen.torso_position_m.x() - first_->torso_position_m.x();
  if (seen.fallen) {
    trial_.fell = true;
    trial_.fall = seen_fall(seen);
    return;
  }
  const double w = 1.0 - std::exp(-dt_s / options_.trend_s);
  trend_y_m_ += w * (seen.torso_position_m.y() - trend_y_m_);
  trend_pitch_rad_ += w * (seen.torso_pitch_rad - trend_pitch_rad_);
  const double dy = seen.torso_position_m.y() - trend_y_m_;
  const double dp = seen.torso_pitch_rad - trend_pitch_rad_;
  sum_sq_y_m2_ += dy * dy;
  sum_sq_pitch_rad2_ += dp * dp;
  ++samples_;
  see_foot(left_, seen.left_contact, seen.left_sole_m, seen.time_s, dt_s);
  see_foot(right_, seen.right_contact, seen.right_sole_m, seen.time_s, dt_s);
}

SeenTrial TrialWatcher::summary() const {
  SeenTrial t = trial_;
  if (samples_ > 0) {
    // The amplitude of a sine with this RMS.
    t.lateral_sway_m = std::sqrt(2.0 * sum_sq_y_m2_ / static_cast<double>(samples_));
    t.pitch_sway_rad = std::sqrt(2.0 * sum_sq_pitch_rad2_ / static_cast<double>(samples_));
  }
  return t;
}

}  // namespace gaitcoach
