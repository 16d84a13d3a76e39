#include "controller/walk/sine_walk.hpp"

#include <cmath>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

// How long the engine stands after its closing step before it reports stopped: about what the
// simulated Nao takes to stop rocking from side to side once the sway has stopped.
constexpr double kStandAfterStopS = 2.5;

}  // namespace

SineWalkParams SineWalk::params_from(const nlohmann::json& o, double speed_mps, double cycle_s) {
  SineWalkParams p;
  std::vector<std::string> known;
  p.step_timesteps = static_cast<int>(param(o, "step_timesteps", p.step_timesteps, known));
  p.foot_separation_m = param(o, "foot_separation_m", p.foot_separation_m, known);
  p.torso_height_m = param(o, "torso_height_m", p.torso_height_m, known);
  p.sway_m = param(o, "sway_m", p.sway_m, known);
  p.sway_lead = param(o, "sway_lead", p.sway_lead, known);
  p.foot_lift_m = param(o, "foot_lift_m", p.foot_lift_m, known);
  p.double_support_ratio = param(o, "double_support_ratio", p.double_support_ratio, known);
  p.torso_pitch_rad = param(o, "torso_pitch_rad", p.torso_pitch_rad, known);
  p.hip_x_offset_m = param(o, "hip_x_offset_m", p.hip_x_offset_m, known);
  p.arm_swing_rad = param(o, "arm_swing_rad", p.arm_swing_rad, known);
  p.start_blend_s = param(o, "start_blend_s", p.start_blend_s, known);
  p.knee_lead_s = param(o, "knee_lead_s", p.knee_lead_s, known);
  refuse_unknown(o, known, "sine");
  if (p.step_timesteps < 5) throw InputError("sine walk: step_timesteps must be at least 5");
  p.step_length_m = speed_mps * p.step_timesteps * cycle_s;
  if (!(speed_mps > 0) || p.step_length_m > 0.09) {
    throw InputError("sine walk: speed " + std::to_string(speed_mps) + " m/s needs steps of " +
                     std::to_string(p.step_length_m) +
                     " m; the engine takes steps of at most 0.09 m");
  }
  if (p.double_support_ratio < 0 || p.double_support_ratio >= 0.9) {
    throw InputError("sine walk: double_support_ratio must be in [0, 0.9)");
  }
  if (!(p.knee_lead_s >= 0 && p.knee_lead_s <= 0.1)) {
    throw InputError("sine walk: knee_lead_s must lie in [0, 0.1] s");
  }
  return p;
}

SineWalk::SineWalk(const SineWalkParams& params, double speed_mps, double cycle_s)
    : p_(params),
      speed_mps_(speed_mps),
      cycle_s_(cycle_s),
      step_s_(params.step_timesteps * cycle_s),
      blend_(params.start_blend_s),
      knee_lead_(params.knee_lead_s, cycle_s) {
  gait_time_s_ = -p_.sway_lead * step_s_;
  step_.left_swings = true;
  step_.stance_x = step_.swing_from_x = 0.0;
  step_.swing_to_x = 0.5 * p_.step_length_m;  // the first step is half a step
  step_.torso_from_x = 0.0;
  step_.torso_to_x = 0.25 * p_.step_length_m;
}

nlohmann::json SineWalk::parameters() const {
  return {{"engine", "sine"},
          {"speed_mps", speed_mps_},
          {"cycle_s", cycle_s_},
          {"step_timesteps", p_.step_timesteps},
          {"step_duration_s", step_s_},
          {"step_length_m", p_.step_length_m},
          {"foot_separation_m", p_.foot_separation_m},
          {"torso_height_m", p_.torso_height_m},
          {"sway_m", p_.sway_m},
          {"sway_lead", p_.sway_lead},
          {"foot_lift_m", p_.foot_lift_m},
          {"double_support_ratio", p_.double_support_ratio},
          {"torso_pitch_rad", p_.torso_pitch_rad},
          {"hip_x_offset_m", p_.hip_x_offset_m},
          {"arm_swing_rad", p_.arm_swing_rad},
          {"knee_lead_s", p_.knee_lead_s}};
}

void SineWalk::plan_next_step() {
  (step_.left_swings ? left_x_ : right_x_) = step_.swing_to_x;
  ++step_index_;
  Step next;
  next.left_swings = !step_.left_swings;
  next.stance_x = step_.left_swings ? left_x_ : right_x_;
  next.swing_from_x = step_.left_swings ? right_x_ : left_x_;
  next.torso_from_x = step_.torso_to_x;
  if (stop_requested_ && final_step_ < 0) final_step_ = step_index_;
  if (step_index_ == final_step_) {
    next.swing_to_x = next.stance_x;  // close the feet
    next.torso_to_x = next.stance_x;
  } else {
    next.swing_to_x = next.stance_x + p_.step_length_m;
    next.torso_to_x = 0.5 * (next.stance_x + next.swing_to_x);
  }
  step_ = next;
}

JointCommand SineWalk::step(const SensorFrame& frame) {
  JointCommand command;
  command.stiffness.fill(1.0);
  const double blend_t = time_s_;
  time_s_ += cycle_s_;
  // Asked to stop before the first lift: there is nothing to finish.
  if (stop_requested_ && final_step_ < 0 && gait_time_s_ < 0) final_step_ = 0, step_index_ = 1;
  const bool standing = final_step_ >= 0 && step_index_ > final_step_;

  double sway = 0.0, arm = 0.0, torso_x = 0.0, left_z = 0.0, right_z = 0.0;
  double left_x = left_x_, right_x = right_x_;
  phase_.reset();
  if (standing) {
    torso_x = 0.5 * (left_x_ + right_x_);
    if (standing_since_s_ < 0) standing_since_s_ = time_s_;
    stopped_ = time_s_ - standing_since_s_ >= kStandAfterStopS;
  } else if (blend_.done(blend_t)) {
    const double tau = gait_time_s_;
    gait_time_s_ += cycle_s_;
    const double lead_s = p_.sway_lead * step_s_;
    const double sway_end = final_step_ >= 0 ? (final_step_ + 1) * step_s_ - lead_s : 1e18;
    if (tau < sway_end) {
      const double arg = M_PI * (tau + lead_s) / step_s_;
      const double envelope = smoothstep((tau + lead_s) / step_s_);
      sway = -p_.sway_m * envelope * std::sin(arg);
      arm = -p_.arm_swing_rad * envelope * std::sin(arg);
    }
    torso_x = step_.torso_from_x;
    if (tau >= 0) {
      const double s = std::clamp(tau / step_s_ - step_index_, 0.0, 1.0);
      const double ds = p_.double_support_ratio;
      // The closing step ends the walk gently. Its foot comes down at the end of the step, not
      // half a double support before it: set down later and more slowly, it lands flatter (a
      // sole that lands tilted stays tilted once loaded, and leaves the Nao on the edge of one
      // foot or rocking on its heels). And the torso, which covers half a step in it, sets off at
      // walking speed and slows evenly to rest over the feet, instead of halving its speed and
      // then stopping dead.
      const bool closing = step_index_ == final_step_;
      const double swing_span = closing ? 1.0 - 0.5 * ds : 1.0 - ds;
      const double sigma = std::clamp((s - 0.5 * ds) / swing_span, 0.0, 1.0);
      const double swing_x = step_.swing_from_x + (step_.swing_to_x - step_.swing_from_x) *
                                                      (0.5 - 0.5 * std::cos(M_PI * sigma));
      const double lift = p_.foot_lift_m * std::sin(M_PI * sigma);
      const double torso_s = closing ? s * (2.0 - s) : s;
      torso_x = step_.torso_from_x + (step_.torso_to_x - step_.torso_from_x) * torso_s;
      if (step_.left_swings) {
        left_x = swing_x;
        left_z = lift;
        right_x = step_.stance_x;
      } else {
        right_x = swing_x;
        right_z = lift;
        left_x = step_.stance_x;
      }
      phase_ = std::fmod(tau / (2.0 * step_s_), 1.0);
      if ((tau + cycle_s_) / step_s_ - step_index_ >= 1.0 - 1e-9) plan_next_step();
    }
  }

  JointArray<double> q{};
  arms_posture(arm, q);
  FeetTarget feet;
  const double x0 = p_.hip_x_offset_m - torso_x;
  feet.left_m = {left_x + x0, 0.5 * p_.foot_separation_m - sway, -p_.torso_height_m + left_z};
  feet.right_m = {right_x + x0, -0.5 * p_.foot_separation_m - sway, -p_.torso_height_m + right_z};
  legs_from_feet(nao_kinematics(), feet, p_.torso_pitch_rad, 0.0, q);
  knee_lead_.apply(q, blend_.done(blend_t));
  command.position_rad = blend_.done(blend_t) ? q : blend_.apply(frame, q, blend_t);
  return command;
}

}  // namespace gaitcoach::controller
