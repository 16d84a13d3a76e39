#include "controller/walk/footstep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

namespace {

constexpr int kMaxSteps = 100000;

void require(bool ok, const char* field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << "straight walk plan: " << field << " is " << value << ", expected " << expected;
  throw InputError(msg.str());
}

Eigen::Vector2d lerp(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double s) {
  return (1.0 - s) * a + s * b;
}

// Zero velocity and acceleration at both ends.
double quintic(double s) {
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

Side other(Side s) {
  return s == Side::kLeft ? Side::kRight : Side::kLeft;
}

}  // namespace

StraightWalkPlan::StraightWalkPlan(const StraightWalkParams& p) : params_(p) {
  require(std::isfinite(p.step_length_m), "step_length_m", p.step_length_m, "a finite length");
  require(std::isfinite(p.step_duration_s) && p.step_duration_s > 0.0, "step_duration_s",
          p.step_duration_s, "a positive duration");
  require(std::isfinite(p.double_support_ratio) && p.double_support_ratio >= 0.0 &&
              p.double_support_ratio < 1.0,
          "double_support_ratio", p.double_support_ratio, "a ratio in [0, 1)");
  require(std::isfinite(p.foot_separation_m) && p.foot_separation_m > 0.0, "foot_separation_m",
          p.foot_separation_m, "a positive distance");
  require(p.step_count >= 1 && p.step_count <= kMaxSteps, "step_count", p.step_count, "1..100000");
  require(std::isfinite(p.step_height_m) && p.step_height_m >= 0.0, "step_height_m",
          p.step_height_m, "a height of 0 or more");
  require(std::isfinite(p.stand_s) && p.stand_s >= 0.0, "stand_s", p.stand_s,
          "a duration of 0 or more");

  const double step_s = p.step_duration_s;
  double_support_s_ = p.double_support_ratio * step_s;
  single_support_s_ = step_s - double_support_s_;
  const int count = p.step_count + (p.end_with_feet_together ? 1 : 0);

  Eigen::Vector2d left(0.0, p.foot_separation_m / 2.0);
  Eigen::Vector2d right(0.0, -p.foot_separation_m / 2.0);
  Side foot = p.first_swing;
  for (int k = 0; k < count; ++k) {
    left_before_.push_back(left);
    right_before_.push_back(right);
    Eigen::Vector2d& moving = foot == Side::kLeft ? left : right;
    Footstep f;
    f.index = k;
    f.foot = foot;
    f.from_x_m = moving.x();
    f.x_m = (std::min(k, p.step_count - 1) + 1) * p.step_length_m;
    f.y_m = moving.y();
    f.start_s = p.stand_s + k * step_s + double_support_s_;
    f.end_s = p.stand_s + (k + 1) * step_s;
    footsteps_.push_back(f);
    moving.x() = f.x_m;
    foot = other(foot);
  }
  left_before_.push_back(left);
  right_before_.push_back(right);
  walk_end_s_ = p.stand_s + count * step_s + double_support_s_;
  duration_s_ = walk_end_s_ + p.stand_s;
}

Eigen::Vector2d StraightWalkPlan::stance_point(int step) const {
  const auto k = static_cast<std::size_t>(step);
  return footsteps_[k].foot == Side::kLeft ? right_before_[k] : left_before_[k];
}

Eigen::Vector2d StraightWalkPlan::final_centre() const {
  return (left_before_.back() + right_before_.back()) / 2.0;
}

Eigen::Vector2d StraightWalkPlan::zmp_reference_m(double t_s) const {
  const Eigen::Vector2d start_centre = (left_before_[0] + right_before_[0]) / 2.0;
  const double step_s = params_.step_duration_s;
  const double tau = t_s - walk_start_s();
  if (!(tau >= 0.0)) return start_centre;  // also a NaN time
  const int count = static_cast<int>(footsteps_.size());
  const int k = std::min(static_cast<int>(std::floor(tau / step_s)), count);
  const double within = std::clamp(tau - k * step_s, 0.0, tau);
  const Eigen::Vector2d from = k == 0 ? start_centre : stance_point(k - 1);
  const Eigen::Vector2d to = k == count ? final_centre() : stance_point(k);
  if (within < double_support_s_) return lerp(from, to, within / double_support_s_);
  return to;
}

ZmpReference StraightWalkPlan::sample_zmp_reference(double dt_s) const {
  require(std::isfinite(dt_s) && dt_s > 0.0, "the sampling dt_s", dt_s, "a positive period");
  const double samples = std::floor(duration_s_ / dt_s + 1e-9) + 1.0;
  require(samples <= 1e8, "the sampling dt_s", dt_s, "a period giving at most 1e8 samples");
  ZmpReference ref;
  ref.dt_s = dt_s;
  const auto n = static_cast<std::size_t>(samples);
  ref.x_m.reserve(n);
  ref.y_m.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d z = zmp_reference_m(static_cast<double>(i) * dt_s);
    ref.x_m.push_back(z.x());
    ref.y_m.push_back(z.y());
  }
  return ref;
}

FeetState StraightWalkPlan::feet_at(double t_s) const {
  FeetState s;
  const double step_s = params_.step_duration_s;
  const int count = static_cast<int>(footsteps_.size());
  const double tau = t_s - walk_start_s();
  const auto place = [&](int k) {
    const auto i = static_cast<std::size_t>(k);
    s.left_m << left_before_[i], 0.0;
    s.right_m << right_before_[i], 0.0;
  };
  if (!(tau >= 0.0)) {
    place(0);
    return s;
  }
  const double walk_s = walk_end_s_ - walk_start_s();
  s.phase = std::fmod(std::min(tau, walk_s) / (2.0 * step_s), 1.0);
  const int k = std::min(static_cast<int>(std::floor(tau / step_s)), count);
  s.step_index = k;
  place(k);
  if (k == count) return s;
  const double within = std::clamp(tau - k * step_s, 0.0, step_s);
  if (within < double_support_s_) return s;

  const Footstep& f = footsteps_[static_cast<std::size_t>(k)];
  const double progress = std::clamp((within - double_support_s_) / single_support_s_, 0.0, 1.0);
  s.swing_progress = progress;
  s.stance = f.foot == Side::kLeft ? Stance::kRight : Stance::kLeft;
  Eigen::Vector3d& swing = f.foot == Side::kLeft ? s.left_m : s.right_m;
  if (progress >= 1.0) {
    swing << f.x_m, f.y_m, 0.0;
    return s;
  }
  const double q = quintic(progress);
  swing.x() = (1.0 - q) * f.from_x_m + q * f.x_m;
  swing.z() = params_.step_height_m * (1.0 - std::cos(2.0 * std::numbers::pi * progress)) / 2.0;
  return s;
}

}  // namespace gaitcoach::controller
