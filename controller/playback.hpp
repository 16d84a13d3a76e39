#pragma once

#include <optional>

#include "controller/policy.hpp"
#include "controller/walk_cycle.hpp"

namespace gaitcoach {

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

}  // namespace gaitcoach
