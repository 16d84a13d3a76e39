#pragma once

#include <Eigen/Core>
#include <optional>

#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// How far a handle is turned from where the person holds it when not correcting, as the person
// sees it: roll about the direction they face (> 0: the handle's right side down), pitch about
// the line through their shoulders (> 0: tilted forward, its top away from them). Only these two
// can be had from an accelerometer, which senses the direction of gravity and not the turn about
// it (yaw).
struct HandleTilt {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

// The tilt of a handle whose accelerometer reads `reading` now and read `neutral` in the
// neutral pose (both at rest, in the handle's frame of HandEvent::accel_g, any length). The
// axes are those of the neutral pose: up along `neutral`, right along the handle's x made
// square to it, forward up x right. A handle held at any angle in the neutral pose (a Wiimote
// pointing ahead, a Nunchuk upright) tilts the same way. nullopt for a zero reading or a neutral
// whose x axis is (nearly) vertical, where roll is not defined.
std::optional<HandleTilt> tilt_from_neutral(const Eigen::Vector3d& neutral,
                                            const Eigen::Vector3d& reading);

// The direction of gravity out of a handle's accelerometer: a first-order low-pass of the
// readings with time constant `time_constant_s` (0: none), which leaves the slow turning of the
// wrists and takes away the shaking of the hands and the jolts of moving the handle.
class GravityFilter {
 public:
  explicit GravityFilter(double time_constant_s) : time_constant_s_(time_constant_s) {}
  // A reading at time_s (never earlier than the last one; an earlier one counts as simultaneous).
  void add(double time_s, const Eigen::Vector3d& reading_g);
  // nullopt before the first reading.
  const std::optional<Eigen::Vector3d>& gravity() const { return gravity_; }

 private:
  double time_constant_s_;
  std::optional<Eigen::Vector3d> gravity_;
  double last_time_s_ = 0.0;
};

}  // namespace gaitcoach::teacher
