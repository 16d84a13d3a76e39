#include "controller/walk/zmp_walk.hpp"

#include <cmath>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

// Long enough for any trial; the plan is cut short when the walk is asked to stop.
constexpr int kOpenEndedSteps = 4000;

}  // namespace

ZmpWalkParams ZmpWalk::params_from(const nlohmann::json& o, double speed_mps) {
  ZmpWalkParams p;
  std::vector<std::string> known;
  p.step_duration_s = param(o, "step_duration_s", p.step_duration_s, known);
  p.double_support_ratio = param(o, "double_support_ratio", p.double_support_ratio, known);
  p.foot_separation_m = param(o, "foot_separation_m", p.foot_separation_m, known);
  p.com_height_m = param(o, "com_height_m", p.com_height_m, known);
  p.torso_height_m = param(o, "torso_height_m", p.torso_height_m, known);
  p.com_x_offset_m = param(o, "com_x_offset_m", p.com_x_offset_m, known);
  p.foot_lift_m = param(o, "foot_lift_m", p.foot_lift_m, known);
  p.torso_pitch_rad = param(o, "torso_pitch_rad", p.torso_pitch_rad, known);
  p.preview_horizon_s = param(o, "preview_horizon_s", p.preview_horizon_s, known);
  p.ankle_pitch_gyro_gain = param(o, "ankle_pitch_gyro_gain", p.ankle_pitch_gyro_gain, known);
  p.ankle_roll_gyro_gain = param(o, "ankle_roll_gyro_gain", p.ankle_roll_gyro_gain, known);
  p.hip_roll_gyro_gain = param(o, "hip_roll_gyro_gain", p.hip_roll_gyro_gain, known);
  p.ankle_pitch_angle_gain = param(o, "ankle_pitch_angle_gain", p.ankle_pitch_angle_gain, known);
  p.ankle_roll_angle_gain = param(o, "ankle_roll_angle_gain", p.ankle_roll_angle_gain, known);
  p.arm_swing_gain = param(o, "arm_swing_gain", p.arm_swing_gain, known);
  p.start_s = param(o, "start_s", p.start_s, known);
  p.stride_compensation_m = param(o, "stride_compensation_m", p.stride_compensation_m, known);
  p.knee_lead_s = param(o, "knee_lead_s", p.knee_lead_s, known);
  refuse_unknown(o, known, "zmp");
  if (!(p.stride_compensation_m >= 0 && p.stride_compensation_m <= 0.05)) {
    throw InputError("zmp walk: stride_compensation_m must lie in [0, 0.05] m");
  }
  if (!(p.knee_lead_s >= 0 && p.knee_lead_s <= 0.1)) {
    throw InputError("zmp walk: knee_lead_s must lie in [0, 0.1] s");
  }
  p.step_length_m = speed_mps * p.step_duration_s + p.stride_compensation_m;
  if (!(speed_mps > 0) || p.step_length_m > 0.09) {
    throw InputError("zmp walk: speed " + std::to_string(speed_mps) + " m/s needs steps of " +
                     std::to_string(p.step_length_m) +
                     " m (with the stride compensation); the engine takes steps of at most 0.09 m");
  }
  return p;
}

StraightWalkParams ZmpWalk::plan_params(int step_count) const {
  StraightWalkParams s;
  s.step_length_m = p_.step_length_m;
  s.step_duration_s = p_.step_duration_s;
  s.double_support_ratio = p_.double_support_ratio;
  s.foot_separation_m = p_.foot_separation_m;
  s.step_count = step_count;
  s.step_height_m = p_.foot_lift_m;
  s.stand_s = p_.start_s;
  s.first_swing = Side::kLeft;
  s.end_with_feet_together = true;
  return s;
}

ZmpWalk::ZmpWalk(const ZmpWalkParams& params, double speed_mps, double cycle_s)
    : p_(params),
      speed_mps_(speed_mps),
      cycle_s_(cycle_s),
      plan_(std::make_unique<StraightWalkPlan>(plan_params(kOpenEndedSteps))),
      preview_x_(cycle_s, params.com_height_m, params.preview_horizon_s),
      preview_y_(std::make_shared<const PreviewGains>(preview_x_.gains())),
      blend_(0.8 * params.start_s),
      knee_lead_(params.knee_lead_s, cycle_s) {
  window_x_.resize(preview_x_.window_size());
  window_y_.resize(preview_x_.window_size());
}

nlohmann::json ZmpWalk::parameters() const {
  return {{"engine", "zmp"},
          {"speed_mps", speed_mps_},
          {"cycle_s", cycle_s_},
          {"step_duration_s", p_.step_duration_s},
          {"step_length_m", p_.step_length_m},
          {"stride_compensation_m", p_.stride_compensation_m},
          {"double_support_ratio", p_.double_support_ratio},
          {"foot_separation_m", p_.foot_separation_m},
          {"com_height_m", p_.com_height_m},
          {"torso_height_m", p_.torso_height_m},
          {"com_x_offset_m", p_.com_x_offset_m},
          {"foot_lift_m", p_.foot_lift_m},
          {"torso_pitch_rad", p_.torso_pitch_rad},
          {"preview_horizon_s", p_.preview_horizon_s},
          {"ankle_pitch_gyro_gain", p_.ankle_pitch_gyro_gain},
          {"ankle_roll_gyro_gain", p_.ankle_roll_gyro_gain},
          {"hip_roll_gyro_gain", p_.hip_roll_gyro_gain},
          {"ankle_pitch_angle_gain", p_.ankle_pitch_angle_gain},
          {"ankle_roll_angle_gain", p_.ankle_roll_angle_gain},
          {"arm_swing_gain", p_.arm_swing_gain},
          {"knee_lead_s", p_.knee_lead_s}};
}

void ZmpWalk::request_stop() {
  if (stop_requested_) return;
  stop_requested_ = true;
  // The same plan, ending one footstep after the one under way: the first footsteps are
  // identical, and the preview controller sees the new ending coming.
  const FeetState now = plan_->feet_at(time_s_);
  const int steps_done = std::max(0, now.step_index + 1);
  plan_ = std::make_unique<StraightWalkPlan>(plan_params(std::max(1, steps_done + 1)));
}

JointCommand ZmpWalk::step(const SensorFrame& frame) {
  const double t = time_s_;
  time_s_ += cycle_s_;
  for (std::size_t j = 0; j < window_x_.size(); ++j) {
    const Eigen::Vector2d zmp = plan_->zmp_reference_m(t + static_cast<double>(j) * cycle_s_);
    window_x_[j] = zmp.x();
    window_y_[j] = zmp.y();
  }
  const CartState com_x = com_x_;
  const CartState com_y = com_y_;
  com_x_ = preview_x_.step(com_x_, window_x_);
  com_y_ = preview_y_.step(com_y_, window_y_);

  const FeetState feet_world = plan_->feet_at(t);
  const bool walking = t >= plan_->walk_start_s() && t < plan_->walk_end_s();
  phase_ = walking ? std::optional<double>(feet_world.phase) : std::nullopt;
  stopped_ = stop_requested_ && t >= plan_->duration_s();

  const Eigen::Vector3d torso(com_x.position_m - p_.com_x_offset_m, com_y.position_m, 0.0);
  FeetTarget feet;
  feet.left_m = feet_world.left_m - torso;
  feet.right_m = feet_world.right_m - torso;
  feet.left_m.z() -= p_.torso_height_m;
  feet.right_m.z() -= p_.torso_height_m;

  JointArray<double> q{};
  const double lead_m = feet_world.left_m.x() - feet_world.right_m.x();
  arms_posture(-p_.arm_swing_gain * lead_m, q);
  legs_from_feet(nao_kinematics(), feet, p_.torso_pitch_rad, 0.0, q);
  // The footstep that brings the feet together lands level. The walk rocks the torso sideways
  // toward each swing foot (up to about 0.08 rad of roll), so a sole commanded parallel to the
  // torso lands on its outer edge, and once loaded the contact holds it at that tilt (the
  // simulated soles' rolling friction): the torso stays over that foot, rolled, and the other
  // foot hangs in the air. The last swing leg is solved for the torso's measured roll instead,
  // blended in over the swing.
  const int last_footstep = static_cast<int>(plan_->footsteps().size()) - 1;
  if (stop_requested_ && feet_world.step_index == last_footstep &&
      feet_world.stance != Stance::kBoth) {
    const Side swing = feet_world.stance == Stance::kRight ? Side::kLeft : Side::kRight;
    JointArray<double> level{};
    legs_from_feet(nao_kinematics(), feet, p_.torso_pitch_rad,
                   smoothstep(feet_world.swing_progress) * frame.torso_angle_rad[0], level);
    write_leg_angles(read_leg_angles(level, swing), swing, q);
  }

  // The knees lead their planned trajectory (knee_lead_s), against their servos' lag.
  knee_lead_.apply(q, blend_.done(t));

  // Gyro damping: turn the ankles and hips against the torso's rotation.
  if (blend_.done(t)) {
    const double roll_rate = frame.gyroscope_radps[0];
    const double pitch_rate = frame.gyroscope_radps[1];
    // The torso's lean from the attitude the walk commands.
    const double pitch_error = frame.torso_angle_rad[1] - p_.torso_pitch_rad;
    const double roll_error = frame.torso_angle_rad[0];
    for (Joint j : {LAnklePitch, RAnklePitch}) {
      q[j] += p_.ankle_pitch_gyro_gain * pitch_rate + p_.ankle_pitch_angle_gain * pitch_error;
    }
    for (Joint j : {LAnkleRoll, RAnkleRoll}) {
      q[j] += p_.ankle_roll_gyro_gain * roll_rate + p_.ankle_roll_angle_gain * roll_error;
    }
    for (Joint j : {LHipRoll, RHipRoll}) q[j] += p_.hip_roll_gyro_gain * roll_rate;
  }

  JointCommand command;
  command.stiffness.fill(1.0);
  command.position_rad = blend_.done(t) ? q : blend_.apply(frame, q, t);
  return command;
}

}  // namespace gaitcoach::controller
