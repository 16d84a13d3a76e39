#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "teacher_bot/teacher.hpp"
#include "teacher_bot/wiimote.hpp"

namespace gaitcoach {

// How the synthetic teacher decides. The rule is a person's "catch it where it is going": it
// predicts the torso's tilt a moment ahead, p = (tilt − usual tilt) + tilt_rate · lookahead_s,
// and moves the feet toward that side, gain_mm_per_rad · (|p| − deadband_rad) when |p| exceeds
// the deadband. Pitch forward (p > 0 about Y) moves both feet forward (+X), roll to the right
// (p > 0 about X) moves the feet to the right (−Y): all of it for a free foot, stepping under
// the torso, stance_roll_share of it for a foot on the floor.
//
// The gains are the Nao's lever: its centre of mass is about 0.26 m above the soles, so a tilt θ
// carries it 260 mm/rad · θ past the feet. A capture point would look 1/ω = sqrt(h/g) ≈ 0.16 s
// ahead; on the simulated Nao, behind a 0.25 s reaction delay, that much rate feedback set the
// feet swinging at the step frequency and the robot fell sooner than without the teacher, so
// the teacher looks 0.05 s ahead and perceives the torso over 0.05 s. Moving the foot on the
// floor sideways did not help there either (stance_roll_share 0). The deadband ignores the sway
// of an ordinary step, which a person watching learns to tell from trouble; the usual tilt is
// what the robot looked like over the last few seconds.
struct BotTeacherOptions {
  double roll_gain_mm_per_rad = 260.0;
  double pitch_gain_mm_per_rad = 260.0;
  double lookahead_s = 0.05;
  double roll_deadband_rad = 0.04;
  double pitch_deadband_rad = 0.04;
  // The "usual tilt" is the mean of what the teacher saw over about this long (the walk's own
  // lean, which is not trouble).
  double usual_tilt_s = 5.0;
  // A person sees the torso's motion over about this long, not the wobble of each footfall:
  // tilt and tilt rate are followed by a first-order lag of this time constant (0: none).
  double perception_s = 0.05;
  // In single support, the part of the sideways correction given to the foot on the floor
  // (the free foot gets all of it; in double support both do).
  double stance_roll_share = 0.0;
  double gamma_mm_per_rad = kPaperGamma_mm_per_rad;
  HandOptions hands;
};

// The synthetic teacher's real-time corrections: the rule above gives the foot displacements it
// wants, which become handle angles, which its hands (reaction delay, noise, range, rate) turn
// into what the Wiimote and Nunchuk actually report, which the axis model maps to millimetres.
// It sees only the Observation it is handed. Deterministic for the seed of each run.
class BotTeacher : public Teacher {
 public:
  // Throws InputError for negative gains, deadbands or lookahead, a usual_tilt_s that is not
  // positive, or bad hand or mapping options.
  explicit BotTeacher(BotTeacherOptions options = {}, std::uint64_t seed = 1);

  void reset(std::uint64_t seed) override;
  FootCorrection correct(const Observation& seen, double time_s) override;
  std::string name() const override { return "bot"; }
  std::vector<std::pair<std::string, double>> parameters() const override;

  // What the rule asked for at the last call, before the hands (for logs and tests).
  const FootCorrection& wanted() const { return wanted_; }
  const BotTeacherOptions& options() const { return options_; }

 private:
  BotTeacherOptions options_;
  WiimoteMapping mapping_;
  HandModel hands_;
  std::optional<double> usual_roll_rad_;
  std::optional<double> usual_pitch_rad_;
  // What the teacher perceives: {roll, pitch} deviations and {roll, pitch} rates.
  std::array<double, 4> perceived_{};
  double last_time_s_ = 0.0;
  FootCorrection wanted_;
};

}  // namespace gaitcoach
