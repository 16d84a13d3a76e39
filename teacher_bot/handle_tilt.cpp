#include "teacher_bot/handle_tilt.hpp"
#include "teacher_bot/uses.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace gaitcoach::teacher {

std::optional<HandleTilt> tilt_from_neutral(const Eigen::Vector3d& neutral,
                                            const Eigen::Vector3d& reading) {
  // An accelerometer at rest reads the floor's push, opposite to gravity: "up" in the handle.
  if (!(neutral.norm() > 0.0) || !(reading.norm() > 0.0)) return std::nullopt;
  const Eigen::Vector3d up = neutral.normalized();
  Eigen::Vector3d right = Eigen::Vector3d::UnitX() - up.x() * up;
  // Held with its x axis within about 6 degrees of vertical, the neutral has no "right".
  if (right.norm() < 0.1) return std::nullopt;
  right.normalize();
  const Eigen::Vector3d forward = up.cross(right);
  const Eigen::Vector3d g = reading.normalized();
  // Turned right side down, the handle's right axis dips and "up" gains a part against it.
  HandleTilt tilt;
  tilt.roll_rad = std::atan2(-g.dot(right), g.dot(up));
  tilt.pitch_rad = std::atan2(-g.dot(forward), g.dot(up));
  return tilt;
}

void GravityFilter::add(double time_s, const Eigen::Vector3d& reading_g) {
  if (!gravity_ || time_constant_s_ <= 0.0) {
    gravity_ = reading_g;
  } else {
    const double dt_s = std::max(0.0, time_s - last_time_s_);
    const double w = 1.0 - std::exp(-dt_s / time_constant_s_);
    *gravity_ += w * (reading_g - *gravity_);
  }
  last_time_s_ = std::max(last_time_s_, time_s);
}

}  // namespace gaitcoach::teacher
