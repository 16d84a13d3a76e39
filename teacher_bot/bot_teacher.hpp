#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "robot/hip_correction.hpp"
#include "teacher_bot/lean_trim.hpp"
#include "teacher_bot/seen_trial.hpp"
#include "teacher_bot/teacher.hpp"
#include "teacher_bot/uses.hpp"
#include "teacher_bot/wiimote.hpp"

namespace gaitcoach::teacher {

// How the synthetic teacher decides. Its rule has two parts, both "move the feet toward where the
// torso is going": pitch forward (about Y, > 0) moves both feet forward (+X), roll to the right
// (about X, > 0) moves the feet to the right (−Y).
//
// The slow part, on by default, keeps the robot upright: the tilt averaged over about a walk
// cycle (the lean; the sway of the steps averages out) against what the robot looked like when
// it walked well, lean_gain_mm_per_rad per radian beyond a deadband, on both feet. A drifting
// lean is what a person sees coming, and a reaction delay does not spoil a correction this slow.
//
// The fast part, off by default, is "catch it where it is going": it predicts the tilt a
// moment ahead, p = (tilt − usual tilt) + tilt_rate · lookahead_s, and moves the feet
// gain_mm_per_rad · (|p| − deadband_rad) when |p| exceeds the deadband: all of it for a free
// foot, stepping under the torso, stance_roll_share of it for a foot on the floor. Its natural
// gain is the Nao's lever (the centre of mass about 0.26 m above the soles: 260 mm/rad), but
// the tilt it reacts to is mostly the walk's own sway, which leaves any deadband every step. The
// usual tilt is what the robot looked like over the last few seconds. Why it is off by default,
// with the measurements: docs/teacher.md.
struct BotTeacherOptions {
  // The fast part's gains; 0 (the default) switches it off.
  double roll_gain_mm_per_rad = 0.0;
  double pitch_gain_mm_per_rad = 0.0;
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
  // The slow part of the rule, "keep it upright": a person sees the robot start to lean and
  // trims both feet under the lean over the next steps, which a reaction delay does not spoil.
  // The lean is the tilt averaged over about lean_s (a walk cycle or so, which averages the
  // sway of the steps out), judged against how the walk looks when it goes well: the tilt the
  // teacher saw while watching the walk before (lean_reference_roll_rad, _pitch_rad; know_walk
  // sets them) or, when it has not watched it, the mean tilt from lean_reference_start_s to
  // lean_reference_end_s of each run. The trim starts at lean_reference_start_s when the walk
  // is known, at lean_reference_end_s when it is not; a walk's first seconds can be a poor
  // reference, which is why the teacher watches the walk first (docs/teacher.md). Beyond the
  // deadband, the feet go lean_gain_mm_per_rad per radian toward the lean (the same directions
  // as above; a negative gain reverses them). 0 switches the trim off.
  double lean_roll_gain_mm_per_rad = 500.0;
  double lean_pitch_gain_mm_per_rad = 500.0;
  double lean_s = 1.0;
  double lean_roll_deadband_rad = 0.0;
  double lean_pitch_deadband_rad = 0.0;
  double lean_reference_start_s = 2.0;
  double lean_reference_end_s = 6.0;
  // The walk's mean tilt as the teacher watched it, in radians; NaN: from each run's first
  // seconds.
  double lean_reference_roll_rad = std::numeric_limits<double>::quiet_NaN();
  double lean_reference_pitch_rad = std::numeric_limits<double>::quiet_NaN();
  double gamma_mm_per_rad = kPaperGamma_mm_per_rad;
  HandOptions hands;
  // The joints interface (BotHipTeacher, the AAMAS paper's): the lean trim bends both hips by
  // these many radians per radian of lean, and the handles turn the hips this many radians per
  // radian of handle roll or pitch. A hip roll or pitch offset turns the torso by as much the
  // other way while the feet stay on the floor, so a gain of 1 is what undoes the lean seen.
  // The AAMAS paper does not give its handles' scale. 0.2 is the feet interface's sensitivity
  // in angle: gamma, 50 mm per radian, over the Nao's hip height of about 0.26 m; why not
  // 1 rad per rad: docs/teacher.md.
  double lean_roll_joint_gain = 1.0;
  double lean_pitch_joint_gain = 1.0;
  double joint_rad_per_handle_rad = 0.2;
};

// The lean trim's part of the options.
LeanTrimOptions lean_trim_options(const BotTeacherOptions& options);

// Sets the option `name` (the names parameters() reports) to `value`; throws InputError naming
// the option for an unknown name. The values are checked when a BotTeacher is made.
void set_bot_teacher_option(BotTeacherOptions& options, const std::string& name, double value);
// The teacher's lean reference from what it watched of the walk (phase 2's executions, or a
// watch before the demonstration): the torso's mean tilt while the walk went well, for each axis
// whose reference the options do not already hold (NaN). Returns the tilt it saw, or nullopt,
// leaving the options as they were, when no trial walked well for any time.
std::optional<WalkingTilt> know_walk(BotTeacherOptions& options, const SeenExecution& watched);
// The names set_bot_teacher_option knows, in the order parameters() reports them (the feet
// interface's and the joints interface's).
std::vector<std::string> bot_teacher_option_names();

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
  LeanTrim lean_trim_;
  double last_time_s_ = 0.0;
  FootCorrection wanted_;
};

// The same teacher through the AAMAS paper's interface: it holds a handle in each hand, and
// rolling or pitching one bends that half of the robot the same way (Figure 2 there): the
// Nunchuk's roll and pitch offset the left hip roll and hip pitch, the Wiimote's the right,
// joint_rad_per_handle_rad radians per radian. Only the lean trim of BotTeacher's rule is there
// (its fast part is in millimetres of foot and is refused): the torso leaning forward (pitch
// > 0) or to its right (roll > 0) beyond the reference raises both hip pitches (rolls) by
// lean_pitch_joint_gain (lean_roll_joint_gain) times the lean, which turns the torso back with
// the feet planted. The same hands: reaction delay, noise, range and rate, in handle radians.
// Deterministic for the seed of each run.
class BotHipTeacher : public HipTeacher {
 public:
  // Throws InputError for a non-zero fast gain, a non-finite joint gain, a joint_rad_per_handle_rad
  // that is not positive, and every lean and hand option BotTeacher refuses.
  explicit BotHipTeacher(BotTeacherOptions options = {}, std::uint64_t seed = 1);

  void reset(std::uint64_t seed) override;
  HipCorrection correct(const Observation& seen, double time_s) override;
  std::string name() const override { return "bot"; }
  std::vector<std::pair<std::string, double>> parameters() const override;

  // What the rule asked for at the last call, before the hands.
  const HipCorrection& wanted() const { return wanted_; }

 private:
  BotTeacherOptions options_;
  HandModel hands_;
  LeanTrim lean_trim_;
  double last_time_s_ = 0.0;
  bool started_ = false;
  HipCorrection wanted_;
};

}  // namespace gaitcoach::teacher
