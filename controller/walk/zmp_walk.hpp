#pragma once

#include <memory>

#include "controller/uses.hpp"
#include "controller/walk/footstep_plan.hpp"
#include "controller/walk/gait_common.hpp"
#include "controller/walk/preview_control.hpp"
#include "controller/walk/walk_engine.hpp"

namespace gaitcoach::controller {

// The ZMP walk, standing in for the papers' W2 (Liu and Veloso's ZMP walk): a footstep plan,
// the ZMP reference it implies, Kajita et al.'s preview control of the centre of mass on the
// cart-table model, swing-foot trajectories, and the legs by inverse kinematics. Like the walk
// engines it stands for, it closes the loop on its sensors: gyro damping at the ankles and hips
// keeps the torso from rocking, which an open-loop replay of its commands cannot do.
struct ZmpWalkParams {
  double step_duration_s = 0.5;
  double step_length_m = 0.0;  // from the speed: speed x step duration + stride compensation
  // Lengthens every planned step by this much beyond speed x step duration, for a robot that
  // covers less than its planned steps. Off by default: with the knee lead below, the simulated
  // Nao makes about 90 % of the requested speed (docs/walk-engines.md).
  double stride_compensation_m = 0.0;
  double double_support_ratio = 0.2;
  double foot_separation_m = 0.10;
  double com_height_m = 0.26;     // the cart-table model's height
  double torso_height_m = 0.300;  // torso origin above the soles
  double com_x_offset_m = -0.01;  // the centre of mass this far ahead of the torso origin
  double foot_lift_m = 0.02;
  double torso_pitch_rad = 0.0;
  double preview_horizon_s = 1.6;
  double ankle_pitch_gyro_gain = 0.05;  // rad of ankle pitch per rad/s of torso pitch rate
  double ankle_roll_gyro_gain = 0.05;
  double hip_roll_gyro_gain = 0.03;
  // Ankle strategy against slow drift: rad of ankle pitch/roll per rad of torso AngleY/AngleX.
  double ankle_pitch_angle_gain = 0.15;
  double ankle_roll_angle_gain = 0.0;
  double arm_swing_gain = 1.5;  // rad of shoulder pitch per metre of foot lead
  double start_s = 1.0;         // standing (and blending into the walk posture) before stepping
  // The knee commands lead the planned trajectory by this much (KneeLead). Without it, the swing
  // knee is 0.11-0.13 rad behind its command as its foot lands in the simulation: the foot lands
  // late and on its toe, the torso pitches forward over it, the trailing foot lifts and is set
  // down again a few centimetres back, and each 5 cm step covers about 3.
  double knee_lead_s = 0.03;
};

class ZmpWalk : public WalkEngine {
 public:
  ZmpWalk(const ZmpWalkParams& params, double speed_mps, double cycle_s);
  static ZmpWalkParams params_from(const nlohmann::json& overrides, double speed_mps);

  std::string name() const override { return "zmp"; }
  nlohmann::json parameters() const override;
  JointCommand step(const SensorFrame& frame) override;
  std::optional<double> phase() const override { return phase_; }
  void request_stop() override;
  bool stopped() const override { return stopped_; }

 private:
  StraightWalkParams plan_params(int step_count) const;

  ZmpWalkParams p_;
  double speed_mps_;
  double cycle_s_;
  std::unique_ptr<StraightWalkPlan> plan_;
  PreviewController preview_x_;
  PreviewController preview_y_;
  CartState com_x_, com_y_;
  StartBlend blend_;
  double time_s_ = 0.0;
  bool stop_requested_ = false;
  bool stopped_ = false;
  std::optional<double> phase_;
  std::vector<double> window_x_, window_y_;
  KneeLead knee_lead_;
};

}  // namespace gaitcoach::controller
