#pragma once

#include "controller/uses.hpp"
#include "controller/walk/gait_common.hpp"
#include "controller/walk/walk_engine.hpp"

namespace gaitcoach::controller {

// The simpler engine, standing in for the papers' W1 (Aldebaran's default walk with 30
// timesteps per step): an open-loop sinusoidal gait generator. Every step lasts a fixed number
// of control cycles; the torso sways sideways on a sine that leads the steps, the swing foot
// lifts on a half sine and moves forward on a cosine profile, the stance foot stays planted.
// It reads no sensor once walking: what it commands depends on time alone.
struct SineWalkParams {
  int step_timesteps = 30;
  double step_length_m = 0.0;  // from the speed: speed x step duration
  double foot_separation_m = 0.10;
  double torso_height_m = 0.300;  // torso origin above the soles
  double sway_m = 0.025;
  double sway_lead = 0.12;  // the sway leads the steps by this fraction of a step
  double foot_lift_m = 0.020;
  double double_support_ratio = 0.4;  // chosen on tuning seeds (docs/walk-engines.md)
  double torso_pitch_rad = 0.0;
  double hip_x_offset_m = 0.015;  // soles this far ahead of the torso origin
  double arm_swing_rad = 0.15;
  double start_blend_s = 1.0;
  double knee_lead_s = 0.02;  // the knee commands lead the gait by this much (KneeLead)
};

class SineWalk : public WalkEngine {
 public:
  SineWalk(const SineWalkParams& params, double speed_mps, double cycle_s);
  static SineWalkParams params_from(const nlohmann::json& overrides, double speed_mps,
                                    double cycle_s);

  std::string name() const override { return "sine"; }
  nlohmann::json parameters() const override;
  JointCommand step(const SensorFrame& frame) override;
  std::optional<double> phase() const override { return phase_; }
  void request_stop() override { stop_requested_ = true; }
  bool stopped() const override { return stopped_; }

 private:
  struct Step {
    bool left_swings = true;
    double stance_x = 0.0, swing_from_x = 0.0, swing_to_x = 0.0;
    double torso_from_x = 0.0, torso_to_x = 0.0;
  };
  void plan_next_step();

  SineWalkParams p_;
  double speed_mps_;
  double cycle_s_;
  double step_s_;
  StartBlend blend_;
  KneeLead knee_lead_;
  double time_s_ = 0.0;       // since the first command
  double gait_time_s_ = 0.0;  // τ: 0 when the first step's lift schedule starts
  int step_index_ = 0;
  Step step_;
  double left_x_ = 0.0, right_x_ = 0.0;
  int final_step_ = -1;  // index of the step that brings the feet together
  bool stop_requested_ = false;
  bool stopped_ = false;
  double standing_since_s_ = -1.0;
  std::optional<double> phase_;
};

}  // namespace gaitcoach::controller
