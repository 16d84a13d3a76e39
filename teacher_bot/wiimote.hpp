#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <random>

#include "robot/foot_correction.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// The four handle axes the RoboCup paper reads (section 2.4), in radians, each handle's own
// right-handed frame. Nunchuk in the left hand, Wiimote in the right.
struct HandleAngles {
  double nunchuk_yaw_rad = 0.0;    // → left foot X
  double nunchuk_pitch_rad = 0.0;  // → left foot Y
  double wiimote_yaw_rad = 0.0;    // → right foot X
  double wiimote_pitch_rad = 0.0;  // → right foot Y

  std::array<double, 4> as_array() const {
    return {nunchuk_yaw_rad, nunchuk_pitch_rad, wiimote_yaw_rad, wiimote_pitch_rad};
  }
  static HandleAngles from_array(const std::array<double, 4>& a) {
    return {a[0], a[1], a[2], a[3]};
  }
};

// The paper's scaling factor: millimetres of foot displacement per radian of handle rotation.
inline constexpr double kPaperGamma_mm_per_rad = 50.0;

// The axis model: each foot displacement is the change of its handle axis from the neutral
// orientation (where the teacher holds the handles when not correcting) times γ.
class WiimoteMapping {
 public:
  // Throws InputError for a γ that is not a positive finite number or a non-finite neutral.
  explicit WiimoteMapping(double gamma_mm_per_rad = kPaperGamma_mm_per_rad,
                          HandleAngles neutral = {});

  FootCorrection correction(const HandleAngles& angles) const;
  // The handle angles that give `correction`: where the teacher must tilt to ask for it.
  HandleAngles angles_for(const FootCorrection& correction) const;

  double gamma_mm_per_rad() const { return gamma_mm_per_rad_; }
  const HandleAngles& neutral() const { return neutral_; }

 private:
  double gamma_mm_per_rad_;
  HandleAngles neutral_;
};

// What a person's hands can do with the handles.
struct HandOptions {
  // Between seeing and the handles starting to move (a person's visual-motor reaction).
  double reaction_delay_s = 0.25;
  // Standard deviation of the hands' imprecision on each axis. The error wanders rather than
  // jitters (a first-order process with `noise_correlation_s`), as a held handle does.
  double noise_rad = 0.02;
  double noise_correlation_s = 0.15;
  // How far from neutral a wrist turns a handle comfortably, on each axis.
  double range_rad = 0.6;
  // How fast a wrist turns a handle.
  double max_rate_radps = 4.0;
};

// The hands that hold the handles: they move toward what the teacher decided `reaction_delay_s`
// ago, imprecisely, within range and rate limits. Deterministic for a seed.
class HandModel {
 public:
  // Throws InputError for a negative or non-finite option (noise_correlation_s, range and rate
  // must be positive).
  HandModel(HandOptions options, HandleAngles neutral, std::uint64_t seed);

  // Back at neutral with nothing decided yet, the noise restarted from `seed`.
  void reset(std::uint64_t seed);
  // The teacher decides `desired` at time_s; returns the angles the handles are at, at time_s.
  // Times must not decrease (InputError otherwise).
  HandleAngles move(const HandleAngles& desired, double time_s);

  const HandOptions& options() const { return options_; }
  const HandleAngles& held() const { return held_; }

 private:
  struct Decision {
    double time_s;
    HandleAngles desired;
  };
  HandOptions options_;
  HandleAngles neutral_;
  std::mt19937_64 rng_;
  std::deque<Decision> pending_;
  HandleAngles target_;
  HandleAngles held_;
  std::array<double, 4> noise_rad_{};
  double last_time_s_ = 0.0;
  bool started_ = false;
};

}  // namespace gaitcoach::teacher
