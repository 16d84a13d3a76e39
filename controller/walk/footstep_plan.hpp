#pragma once

#include <Eigen/Core>
#include <vector>

#include "controller/uses.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::controller {

// A straight walk along world +x, from standing with the feet side by side at
// y = +-foot_separation_m / 2, x = 0. Positions are of the sole frames (l_sole, r_sole) on a
// flat floor at z = 0.
struct StraightWalkParams {
  double step_length_m = 0.04;        // how far each footstep lands ahead of the previous one
  double step_duration_s = 0.5;       // one step: its double support, then its single support
  double double_support_ratio = 0.2;  // of step_duration_s, in [0, 1)
  double foot_separation_m = 0.10;    // lateral distance between the two sole frames
  int step_count = 10;                // footsteps that advance; at least 1
  double step_height_m = 0.02;        // swing-foot lift at mid-swing
  double stand_s = 1.0;               // standing still before the first and after the last step
  Side first_swing = Side::kLeft;
  // One more footstep bringing the trailing foot alongside the leading one.
  bool end_with_feet_together = true;
};

struct Footstep {
  int index = 0;
  Side foot = Side::kLeft;  // the swing foot, which lands here
  double from_x_m = 0.0;    // where that foot lifted off
  double x_m = 0.0;
  double y_m = 0.0;
  double start_s = 0.0;  // its single-support phase (the swing), in plan time
  double end_s = 0.0;
};

enum class Stance { kBoth, kLeft, kRight };

struct FeetState {
  Eigen::Vector3d left_m = Eigen::Vector3d::Zero();  // sole positions in the world
  Eigen::Vector3d right_m = Eigen::Vector3d::Zero();
  Stance stance = Stance::kBoth;
  // 0..1 over a walk cycle of two steps, 0 at the start of the double support before each
  // first_swing footstep; held at 0 before the walk and at its final value after it.
  double phase = 0.0;
  // The footstep being made (its double support or swing); -1 before the walk, the number of
  // footsteps after the last one has landed.
  int step_index = -1;
  double swing_progress = 0.0;  // 0..1 through the current swing, 0 in double support
};

// The ZMP reference sampled at dt_s from t = 0: x_m[k], y_m[k] at t = k dt_s, up to duration.
// std::span(x_m).subspan(k) is the window PreviewController::step wants at step k.
struct ZmpReference {
  double dt_s = 0.0;
  std::vector<double> x_m;
  std::vector<double> y_m;
};

// Footsteps, ZMP reference and swing-foot trajectories of one straight walk. Immutable.
// Timeline: stand_s standing, then for each footstep its double support (the ZMP moves linearly
// from the previous support point to the new stance foot; from the feet's midpoint for the
// first) and its single support (ZMP on the stance foot while the other swings), then one more
// double support moving the ZMP to the midpoint of the final feet, then stand_s standing.
// The swing foot's x follows a quintic (zero velocity and acceleration at lift-off and landing),
// its height (1 - cos 2 pi s) / 2 * step_height_m; its y stays in its lane.
class StraightWalkPlan {
 public:
  // Throws InputError naming the field when a parameter is out of range or not finite.
  explicit StraightWalkPlan(const StraightWalkParams& params);

  const StraightWalkParams& params() const { return params_; }
  const std::vector<Footstep>& footsteps() const { return footsteps_; }
  double duration_s() const { return duration_s_; }
  double walk_start_s() const { return params_.stand_s; }
  double walk_end_s() const { return walk_end_s_; }  // the final double support's end
  double single_support_s() const { return single_support_s_; }
  double double_support_s() const { return double_support_s_; }

  // Times before 0 or after duration_s() give the standing values.
  Eigen::Vector2d zmp_reference_m(double t_s) const;
  ZmpReference sample_zmp_reference(double dt_s) const;
  FeetState feet_at(double t_s) const;

 private:
  Eigen::Vector2d stance_point(int step) const;  // where the ZMP rests during step's swing
  Eigen::Vector2d final_centre() const;

  StraightWalkParams params_;
  std::vector<Footstep> footsteps_;
  // Both feet just before footstep k's double support; entry [size] is the final stance.
  std::vector<Eigen::Vector2d> left_before_;
  std::vector<Eigen::Vector2d> right_before_;
  double single_support_s_ = 0.0;
  double double_support_s_ = 0.0;
  double walk_end_s_ = 0.0;
  double duration_s_ = 0.0;
};

}  // namespace gaitcoach::controller
