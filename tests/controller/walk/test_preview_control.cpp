#include "controller/walk/preview_control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "controller/walk/footstep_plan.hpp"
#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kDt_s = 0.01;
constexpr double kComHeight_m = 0.26;  // about the Nao's CoM height when walking with bent knees
constexpr double kHorizon_s = 1.6;

struct Trace {
  std::vector<CartState> states;  // states[k] at t = k dt, the state the step k saw
  std::vector<double> zmp_m;      // the cart-table ZMP of states[k]
};

// Drives one axis over the whole reference, the window at step k starting at reference[k].
Trace track(PreviewController& controller, const std::vector<double>& reference,
            CartState initial = {}) {
  Trace run;
  CartState x = initial;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    run.states.push_back(x);
    run.zmp_m.push_back(controller.zmp_m(x));
    x = controller.step(x, std::span(reference).subspan(k));
  }
  return run;
}

double max_abs_error(const std::vector<double>& a, const std::vector<double>& b, std::size_t from,
                     std::size_t to) {
  double worst = 0.0;
  for (std::size_t k = from; k < to; ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

TEST(PreviewGains, PreviewGainsStartAtMinusGiAndFadeOverTheHorizon) {
  const PreviewGains g = compute_preview_gains(kDt_s, kComHeight_m, kHorizon_s);
  ASSERT_EQ(g.preview_gain.size(), 160u);
  EXPECT_GT(g.integral_gain, 0.0);
  EXPECT_EQ(g.preview_gain.front(), -g.integral_gain);
  EXPECT_LT(std::abs(g.preview_gain.back()), 1e-3 * std::abs(g.preview_gain.front()));
  EXPECT_GT(g.riccati_iterations, 0);
  for (double v : g.preview_gain) EXPECT_TRUE(std::isfinite(v));
  // A standing robot stays put: the preview gains cancel the state gain on the CoM position.
  double sum = 0.0;
  for (double v : g.preview_gain) sum += v;
  EXPECT_NEAR(sum, -g.state_gain(0), 1e-3 * std::abs(g.state_gain(0)));
}

TEST(PreviewController, TracksAStepInTheZmpReference) {
  PreviewController controller(kDt_s, kComHeight_m, kHorizon_s);
  const double step_m = 0.05;
  std::vector<double> reference(600, 0.0);  // 6 s, the step at 2 s
  for (std::size_t k = 200; k < reference.size(); ++k) reference[k] = step_m;
  const Trace run = track(controller, reference);

  // The preview moves the CoM before the step, the ZMP error stays bounded, and the CoM
  // settles on the new ZMP.
  EXPECT_GT(run.states[195].position_m, 0.001);
  EXPECT_LT(max_abs_error(run.zmp_m, reference, 0, reference.size()), step_m);
  EXPECT_LT(max_abs_error(run.zmp_m, reference, 300, reference.size()), 1e-4);
  const CartState& end = run.states.back();
  EXPECT_NEAR(end.position_m, step_m, 1e-4);
  EXPECT_NEAR(end.velocity_mps, 0.0, 1e-4);
  EXPECT_NEAR(end.acceleration_mps2, 0.0, 1e-3);
}

TEST(PreviewController, CopiesShareGainsButNotTheIntegratedError) {
  PreviewController x(kDt_s, kComHeight_m, kHorizon_s);
  PreviewController y = x;
  EXPECT_EQ(&x.gains(), &y.gains());
  const std::vector<double> reference(200, 0.02);
  x.step({}, reference);
  EXPECT_NE(x.integrated_error_m(), 0.0);
  EXPECT_EQ(y.integrated_error_m(), 0.0);
  x.reset();
  EXPECT_EQ(x.integrated_error_m(), 0.0);
}

TEST(PreviewController, SameInputsGiveBitIdenticalStates) {
  std::vector<double> reference(400);
  for (std::size_t k = 0; k < reference.size(); ++k) reference[k] = 0.03 * std::sin(0.05 * k);
  PreviewController a(kDt_s, kComHeight_m, kHorizon_s);
  PreviewController b(kDt_s, kComHeight_m, kHorizon_s);
  const Trace ra = track(a, reference);
  const Trace rb = track(b, reference);
  for (std::size_t k = 0; k < reference.size(); ++k) {
    ASSERT_EQ(ra.states[k].position_m, rb.states[k].position_m);
    ASSERT_EQ(ra.states[k].acceleration_mps2, rb.states[k].acceleration_mps2);
  }
}

TEST(PreviewController, ShortWindowIsContinuedWithItsLastValue) {
  PreviewController a(kDt_s, kComHeight_m, kHorizon_s);
  PreviewController b = a;
  const CartState start{0.01, 0.02, 0.1};
  const std::vector<double> full(a.window_size(), 0.04);
  const std::vector<double> one(1, 0.04);
  const CartState sa = a.step(start, full);
  const CartState sb = b.step(start, one);
  EXPECT_EQ(sa.position_m, sb.position_m);
  EXPECT_EQ(sa.velocity_mps, sb.velocity_mps);
  EXPECT_EQ(sa.acceleration_mps2, sb.acceleration_mps2);
}

TEST(PreviewController, BadParametersAreInputErrors) {
  EXPECT_THROW(PreviewController(0.0, kComHeight_m, kHorizon_s), InputError);
  EXPECT_THROW(PreviewController(kDt_s, -0.2, kHorizon_s), InputError);
  EXPECT_THROW(PreviewController(kDt_s, kComHeight_m, 0.001), InputError);
  EXPECT_THROW(PreviewController(kDt_s, kComHeight_m, kHorizon_s, 0.0), InputError);
  EXPECT_THROW(PreviewController(kDt_s, kComHeight_m, kHorizon_s, 1.0, std::nan("")), InputError);
  PreviewController c(kDt_s, kComHeight_m, kHorizon_s);
  EXPECT_THROW(c.step({}, std::span<const double>()), InputError);
  const std::vector<double> bad = {0.0, 0.0, INFINITY};
  EXPECT_THROW(c.step({}, bad), InputError);
  EXPECT_THROW(c.step({std::nan(""), 0.0, 0.0}, std::vector<double>{0.0}), InputError);
}

StraightWalkParams ten_steps() {
  StraightWalkParams p;
  p.step_length_m = 0.05;
  p.step_duration_s = 0.5;
  p.double_support_ratio = 0.2;
  p.foot_separation_m = 0.10;
  p.step_count = 10;
  p.step_height_m = 0.02;
  p.stand_s = 1.0;
  return p;
}

struct PlanTracking {
  double max_error_x_m = 0.0;
  double max_error_y_m = 0.0;
  Trace x, y;
  ZmpReference ref;
};

PlanTracking track_plan(const StraightWalkParams& params, double dt_s, double jerk_weight) {
  PlanTracking t;
  t.ref = StraightWalkPlan(params).sample_zmp_reference(dt_s);
  PreviewController cx(dt_s, kComHeight_m, kHorizon_s, 1.0, jerk_weight);
  PreviewController cy = cx;
  t.x = track(cx, t.ref.x_m);
  t.y = track(cy, t.ref.y_m);
  t.max_error_x_m = max_abs_error(t.x.zmp_m, t.ref.x_m, 0, t.ref.x_m.size());
  t.max_error_y_m = max_abs_error(t.y.zmp_m, t.ref.y_m, 0, t.ref.y_m.size());
  return t;
}

TEST(PreviewController, CartTableZmpFollowsATenStepPlan) {
  // The Nao's short pendulum and a 0.1 s double support (the ZMP crossing 10 cm in it) want a
  // lighter jerk weight than Kajita's R = 1e-6 for millimetre tracking.
  for (double dt_s : {0.01, 0.02}) {
    const PlanTracking t = track_plan(ten_steps(), dt_s, 1e-7);
    EXPECT_LT(t.max_error_x_m, 0.005) << "dt " << dt_s;
    EXPECT_LT(t.max_error_y_m, 0.005) << "dt " << dt_s;
    for (std::size_t k = 0; k < t.x.states.size(); ++k) {
      ASSERT_TRUE(std::isfinite(t.x.states[k].position_m) &&
                  std::isfinite(t.y.states[k].position_m));
    }
    // The CoM ends over the middle of the feet, at rest.
    EXPECT_NEAR(t.x.states.back().position_m, t.ref.x_m.back(), 0.001);
    EXPECT_NEAR(t.y.states.back().position_m, t.ref.y_m.back(), 0.001);
    EXPECT_NEAR(t.x.states.back().velocity_mps, 0.0, 0.005);
    // The CoM sways towards each stance foot, but less than the feet are apart.
    double sway_m = 0.0;
    for (const CartState& s : t.y.states) sway_m = std::max(sway_m, std::abs(s.position_m));
    EXPECT_GT(sway_m, 0.005);
    EXPECT_LT(sway_m, ten_steps().foot_separation_m / 2.0);
  }
}

TEST(PreviewController, LighterJerkWeightTracksCloser) {
  const PlanTracking kajita = track_plan(ten_steps(), 0.01, 1e-6);
  const PlanTracking lighter = track_plan(ten_steps(), 0.01, 1e-7);
  EXPECT_LT(kajita.max_error_y_m, 0.01);
  EXPECT_LT(lighter.max_error_y_m, kajita.max_error_y_m);
  EXPECT_LT(lighter.max_error_x_m, kajita.max_error_x_m);
}

TEST(StraightWalkPlan, FeetAlternateAndAdvanceByTheStepLength) {
  const StraightWalkParams p = ten_steps();
  const StraightWalkPlan plan(p);
  const auto& steps = plan.footsteps();
  ASSERT_EQ(steps.size(), 11u);  // ten steps and the closing one
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Footstep& f = steps[k];
    EXPECT_EQ(f.foot, k % 2 == 0 ? p.first_swing : Side::kRight);
    EXPECT_EQ(f.y_m, f.foot == Side::kLeft ? 0.05 : -0.05);
    EXPECT_NEAR(f.end_s - f.start_s, (1.0 - p.double_support_ratio) * p.step_duration_s, 1e-12);
    if (k == 0) {
      EXPECT_NEAR(f.x_m, p.step_length_m, 1e-12);
      EXPECT_EQ(f.from_x_m, 0.0);
    } else if (k < 10) {
      EXPECT_NEAR(f.x_m - steps[k - 1].x_m, p.step_length_m, 1e-12);
      EXPECT_NEAR(f.start_s - steps[k - 1].start_s, p.step_duration_s, 1e-12);
    } else {
      EXPECT_EQ(f.x_m, steps[k - 1].x_m);  // feet together at the end
    }
  }
  StraightWalkParams open = p;
  open.end_with_feet_together = false;
  open.first_swing = Side::kRight;
  const StraightWalkPlan open_plan(open);
  ASSERT_EQ(open_plan.footsteps().size(), 10u);
  EXPECT_EQ(open_plan.footsteps()[0].foot, Side::kRight);
  EXPECT_NEAR(open_plan.footsteps().back().x_m, 10 * p.step_length_m, 1e-12);
}

TEST(StraightWalkPlan, SwingFootLiftsToTheStepHeightAndLandsOnItsFootstep) {
  const StraightWalkParams p = ten_steps();
  const StraightWalkPlan plan(p);
  for (const Footstep& f : plan.footsteps()) {
    const auto foot = [&](const FeetState& s) {
      return f.foot == Side::kLeft ? s.left_m : s.right_m;
    };
    const auto stance = [&](const FeetState& s) {
      return f.foot == Side::kLeft ? s.right_m : s.left_m;
    };
    const FeetState lift = plan.feet_at(f.start_s);
    const FeetState mid = plan.feet_at((f.start_s + f.end_s) / 2.0);
    const FeetState land = plan.feet_at(f.end_s);
    EXPECT_LT((foot(lift) - Eigen::Vector3d(f.from_x_m, f.y_m, 0.0)).norm(), 1e-12);
    EXPECT_NEAR(foot(mid).z(), p.step_height_m, 1e-12);
    EXPECT_NEAR(foot(mid).x(), (f.from_x_m + f.x_m) / 2.0, 1e-12);
    EXPECT_EQ(foot(land), Eigen::Vector3d(f.x_m, f.y_m, 0.0));
    EXPECT_EQ(mid.stance, f.foot == Side::kLeft ? Stance::kRight : Stance::kLeft);
    EXPECT_EQ(mid.step_index, f.index);
    EXPECT_EQ(stance(mid), stance(lift));
    EXPECT_EQ(stance(mid).z(), 0.0);
    // Smooth: the foot is nearly where it was and nearly where it lands just after / before.
    EXPECT_LT((foot(plan.feet_at(f.end_s - 1e-4)) - foot(land)).norm(), 1e-5);
    EXPECT_LT((foot(plan.feet_at(f.start_s + 1e-4)) - foot(lift)).norm(), 1e-5);
    for (double s = 0.0; s <= 1.0; s += 0.01) {
      const Eigen::Vector3d q = foot(plan.feet_at(f.start_s + s * (f.end_s - f.start_s)));
      EXPECT_GE(q.z(), 0.0);
      EXPECT_LE(q.z(), p.step_height_m + 1e-12);
      EXPECT_GE(q.x(), std::min(f.from_x_m, f.x_m) - 1e-12);
      EXPECT_LE(q.x(), std::max(f.from_x_m, f.x_m) + 1e-12);
    }
  }
}

TEST(StraightWalkPlan, ZmpStartsAndEndsCentredAndRestsOnTheStanceFoot) {
  const StraightWalkParams p = ten_steps();
  const StraightWalkPlan plan(p);
  EXPECT_EQ(plan.zmp_reference_m(0.0), Eigen::Vector2d(0.0, 0.0));
  const auto& last = plan.footsteps().back();
  EXPECT_EQ(plan.zmp_reference_m(plan.duration_s()), Eigen::Vector2d(last.x_m, 0.0));
  for (const Footstep& f : plan.footsteps()) {
    const FeetState s = plan.feet_at((f.start_s + f.end_s) / 2.0);
    const Eigen::Vector3d stance = f.foot == Side::kLeft ? s.right_m : s.left_m;
    for (double t : {f.start_s, (f.start_s + f.end_s) / 2.0, f.end_s - 1e-6}) {
      EXPECT_LT((plan.zmp_reference_m(t) - stance.head<2>()).norm(), 1e-12)
          << "footstep " << f.index;
    }
    const FeetState ds = plan.feet_at(f.start_s - plan.double_support_s() / 2.0);
    EXPECT_EQ(ds.stance, Stance::kBoth);
  }
  // Continuous: during double support the ZMP moves at most separation / double-support time.
  const ZmpReference ref = plan.sample_zmp_reference(0.01);
  const double max_step_m =
      0.01 * std::hypot(2 * p.step_length_m, p.foot_separation_m) / plan.double_support_s();
  for (std::size_t k = 1; k < ref.x_m.size(); ++k) {
    ASSERT_LE(std::hypot(ref.x_m[k] - ref.x_m[k - 1], ref.y_m[k] - ref.y_m[k - 1]),
              max_step_m + 1e-12)
        << "sample " << k;
  }
  EXPECT_EQ(ref.x_m.size(),
            static_cast<std::size_t>(std::floor(plan.duration_s() / 0.01 + 1e-9)) + 1);
}

TEST(StraightWalkPlan, PhaseRunsOverTwoSteps) {
  const StraightWalkParams p = ten_steps();
  const StraightWalkPlan plan(p);
  EXPECT_EQ(plan.feet_at(0.0).phase, 0.0);
  EXPECT_EQ(plan.feet_at(0.0).step_index, -1);
  for (const Footstep& f : plan.footsteps()) {
    const double phase = plan.feet_at((f.start_s + f.end_s) / 2.0).phase;
    EXPECT_GE(phase, f.index % 2 == 0 ? 0.0 : 0.5);
    EXPECT_LT(phase, f.index % 2 == 0 ? 0.5 : 1.0);
  }
  const FeetState after = plan.feet_at(plan.duration_s() + 1.0);
  EXPECT_EQ(after.step_index, static_cast<int>(plan.footsteps().size()));
  EXPECT_EQ(after.stance, Stance::kBoth);
  EXPECT_EQ(after.left_m.x(), after.right_m.x());
  for (double t = 0.0; t <= plan.duration_s(); t += 0.013) {
    const FeetState s = plan.feet_at(t);
    ASSERT_TRUE(s.left_m.allFinite() && s.right_m.allFinite() && std::isfinite(s.phase));
    ASSERT_GE(s.phase, 0.0);
    ASSERT_LT(s.phase, 1.0);
  }
}

TEST(StraightWalkPlan, BadParametersAreInputErrors) {
  const auto with = [](auto change) {
    StraightWalkParams p = ten_steps();
    change(p);
    return p;
  };
  EXPECT_THROW(StraightWalkPlan(with([](auto& p) { p.step_duration_s = 0.0; })), InputError);
  EXPECT_THROW(StraightWalkPlan(with([](auto& p) { p.double_support_ratio = 1.0; })), InputError);
  EXPECT_THROW(StraightWalkPlan(with([](auto& p) { p.foot_separation_m = -0.1; })), InputError);
  EXPECT_THROW(StraightWalkPlan(with([](auto& p) { p.step_count = 0; })), InputError);
  EXPECT_THROW(StraightWalkPlan(with([](auto& p) { p.step_length_m = std::nan(""); })), InputError);
  EXPECT_THROW(StraightWalkPlan(ten_steps()).sample_zmp_reference(0.0), InputError);
}

}  // namespace
}  // namespace gaitcoach
