#include "teacher_bot/seen_trial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/error.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {
namespace {

constexpr double kTiltBin_s = 0.25;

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

std::optional<WalkingTilt> SeenExecution::walking_tilt() const {
  WalkingTilt tilt;
  for (const auto& t : trials) {
    tilt.roll_rad += t.walking_roll_rad * t.walking_s;
    tilt.pitch_rad += t.walking_pitch_rad * t.walking_s;
    tilt.seconds += t.walking_s;
  }
  if (!(tilt.seconds > 0)) return std::nullopt;
  tilt.roll_rad /= tilt.seconds;
  tilt.pitch_rad /= tilt.seconds;
  return tilt;
}

TrialWatcher::TrialWatcher() : TrialWatcher(Options{}) {}

TrialWatcher::TrialWatcher(Options options) : options_(options) {
  if (!(options.trend_s > 0) || !(options.catch_touch_s >= 0) || !(options.drag_speed_mps > 0) ||
      !(options.settle_s >= 0) || !(options.before_fall_s >= 0)) {
    throw InputError(
        "trial watcher: trend_s and drag_speed_mps must be positive, catch_touch_s, settle_s and "
        "before_fall_s non-negative");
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
  const double since_start_s = seen.time_s - first_->time_s;
  const auto bin = static_cast<std::size_t>(std::max(0.0, since_start_s) / kTiltBin_s);
  if (tilt_bins_.size() <= bin) tilt_bins_.resize(bin + 1);
  tilt_bins_[bin].roll_sum += seen.torso_roll_rad;
  tilt_bins_[bin].pitch_sum += seen.torso_pitch_rad;
  tilt_bins_[bin].seconds += dt_s;
  ++tilt_bins_[bin].samples;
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
  // Whole quarter seconds from settle_s on, up to before_fall_s before the fall.
  const double end_s = trial_.fell && first_
                           ? last_time_s_ - first_->time_s - options_.before_fall_s
                           : std::numeric_limits<double>::infinity();
  double roll = 0.0, pitch = 0.0;
  long samples = 0;
  for (std::size_t i = 0; i < tilt_bins_.size(); ++i) {
    const double from_s = static_cast<double>(i) * kTiltBin_s;
    if (from_s < options_.settle_s || from_s + kTiltBin_s > end_s) continue;
    roll += tilt_bins_[i].roll_sum;
    pitch += tilt_bins_[i].pitch_sum;
    samples += tilt_bins_[i].samples;
    t.walking_s += tilt_bins_[i].seconds;
  }
  if (samples > 0 && t.walking_s > 0) {
    t.walking_roll_rad = roll / static_cast<double>(samples);
    t.walking_pitch_rad = pitch / static_cast<double>(samples);
  } else {
    t.walking_s = 0.0;
  }
  return t;
}

}  // namespace gaitcoach::teacher
