#pragma once

#include <optional>

#include "controller/cycle/policy.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Plays a walk cycle at its own timing on a robot of any control period. Elapsed time since
// the cycle began maps to a fractional timestep τ = elapsed / timestep_s; the command is the
// linear interpolation between wc(⌊τ⌋) and wc(⌊τ⌋ + 1), taken mod T (docs/playback.md). At
// equal periods this is exactly wc(t), t ← t + 1 mod T.
//
// Coming from standing: over `blend_s` the posture moves from the measured one to the cycle's
// mean posture, then the cycle's swing grows from nothing to full over `ramp_cycles` cycles
// (command = mean + a·(wc(t) − mean), a from 0 to 1), so that the robot is never asked to
// jump into a moving gait.
class CyclePlayer {
 public:
  struct Options {
    double blend_s = 1.0;
    double ramp_cycles = 2.0;
  };
  CyclePlayer(const WalkCycle& cycle, double cycle_s, Options options);
  CyclePlayer(const WalkCycle& cycle, double cycle_s) : CyclePlayer(cycle, cycle_s, Options{}) {}

  // Advances one control cycle and returns the commanded positions for it.
  JointArray<double> next(const SensorFrame& frame);
  // The timestep of the last command (the nearest one when interpolating), -1 while blending.
  int position() const { return position_; }
  // How far the swing has grown, 0..1.
  double amplitude() const { return amplitude_; }
  const WalkCycle& cycle() const { return cycle_; }

 private:
  const WalkCycle& cycle_;
  double cycle_s_;
  Options options_;
  JointArray<double> mean_{};
  std::optional<JointArray<double>> start_;
  long ticks_ = 0;
  int position_ = -1;
  double amplitude_ = 0.0;
};

// When a closed loop may correct. With `during_ramp` (the papers', the policies' default): from
// the first cycle position on, once the start-up blend is over. Without it, the addition
// CorrectionStart (docs/deviations.md): once the player plays the full cycle (the swing grown to
// full) and the sensor smoother's window of `smoothing_window` control cycles holds only
// readings from then on.
class CorrectionStart {
 public:
  CorrectionStart(int smoothing_window, bool during_ramp)
      : window_(smoothing_window), during_ramp_(during_ramp) {}
  // Call once per control cycle, after the player's next().
  bool update(const CyclePlayer& player);

 private:
  int window_;
  bool during_ramp_;
  long full_cycles_ = 0;  // control cycles played at full amplitude
};

// The papers' open-loop walk: the cycle played back in a loop.
class OpenLoopPolicy : public WalkPolicy {
 public:
  OpenLoopPolicy(WalkCycle cycle, std::string name = "open-loop");
  std::string name() const override { return name_; }
  std::unique_ptr<CycleController> start(double cycle_s) const override;
  const WalkCycle& cycle() const { return cycle_; }

 private:
  WalkCycle cycle_;
  std::string name_;
};

JointCommand full_stiffness(const JointArray<double>& positions);

}  // namespace gaitcoach::controller
