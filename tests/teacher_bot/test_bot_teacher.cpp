#include "teacher_bot/bot_teacher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "robot/error.hpp"

namespace gaitcoach {
namespace {

constexpr double kDt_s = 0.02;

Observation upright(double t) {
  Observation o;
  o.time_s = t;
  o.torso_position_m = {0.1 * t, 0.0, 0.3};
  return o;
}

Observation tilted(double t, double roll_rad, double pitch_rad) {
  Observation o = upright(t);
  o.torso_roll_rad = roll_rad;
  o.torso_pitch_rad = pitch_rad;
  o.torso_orientation = Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX());
  return o;
}

// Two seconds upright (the teacher learns how the robot usually looks), then `scene(t)` for
// one second; returns the teacher's corrections during the scene.
std::vector<std::pair<double, FootCorrection>> watch(
    BotTeacher& teacher, const std::function<Observation(double)>& scene) {
  std::vector<std::pair<double, FootCorrection>> out;
  for (int k = 0; k * kDt_s < 2.0 - 1e-9; ++k) teacher.correct(upright(k * kDt_s), k * kDt_s);
  for (int k = 0; k * kDt_s <= 1.0 + 1e-9; ++k) {
    const double t = 2.0 + k * kDt_s;
    out.push_back({t, teacher.correct(scene(t), t)});
  }
  return out;
}

BotTeacherOptions steady_teacher() {
  BotTeacherOptions o;
  o.hands.noise_rad = 0.0;
  return o;
}

TEST(BotTeacher, MovesTheFeetTowardWhereTheTorsoFalls) {
  struct Case {
    const char* what;
    double roll_rad, pitch_rad;
    int x_sign, y_sign;
  };
  // Roll about X > 0 leans the torso to the right (−Y); pitch about Y > 0 leans it forward.
  const Case cases[] = {{"roll right", 0.15, 0.0, 0, -1},
                        {"roll left", -0.15, 0.0, 0, +1},
                        {"pitch forward", 0.0, 0.15, +1, 0},
                        {"pitch backward", 0.0, -0.15, -1, 0}};
  for (const Case& c : cases) {
    BotTeacher teacher(steady_teacher(), 1);
    const auto seen = watch(teacher, [&](double t) { return tilted(t, c.roll_rad, c.pitch_rad); });
    const FootCorrection last = seen.back().second;
    auto sign = [](double v) { return std::abs(v) < 1e-9 ? 0 : (v > 0 ? 1 : -1); };
    EXPECT_EQ(sign(last.left_x_mm), c.x_sign) << c.what;
    EXPECT_EQ(sign(last.right_x_mm), c.x_sign) << c.what;
    EXPECT_EQ(sign(last.left_y_mm), c.y_sign) << c.what;
    EXPECT_EQ(sign(last.right_y_mm), c.y_sign) << c.what;
  }
}

TEST(BotTeacher, MoreTiltMeansALargerCorrectionWithinTheHandlesReach) {
  auto last_y = [](double roll_rad) {
    BotTeacher teacher(steady_teacher(), 1);
    return watch(teacher, [&](double t) { return tilted(t, roll_rad, 0); })
        .back()
        .second.right_y_mm;
  };
  const double small = last_y(0.1), medium = last_y(0.15), large = last_y(0.5);
  EXPECT_LT(small, 0);
  EXPECT_LT(medium, small);
  EXPECT_LE(large, medium);
  // The wrist's range bounds what the Wiimote can ask for: γ × range.
  const BotTeacherOptions o;
  EXPECT_NEAR(large, -o.gamma_mm_per_rad * o.hands.range_rad, 1e-9);
}

TEST(BotTeacher, ATiltRateAloneMakesItReactAhead) {
  BotTeacher teacher(steady_teacher(), 1);
  const auto seen = watch(teacher, [](double t) {
    Observation o = upright(t);
    o.torso_angular_velocity_radps = {2.0, 0.0, 0.0};  // rolling to the right, still upright
    return o;
  });
  EXPECT_LT(seen.back().second.left_y_mm, 0.0);
  EXPECT_LT(seen.back().second.right_y_mm, 0.0);
}

TEST(BotTeacher, SidewaysTheFreeFootStepsUnderTheTorso) {
  BotTeacher teacher(steady_teacher(), 1);
  const auto seen = watch(teacher, [](double t) {
    Observation o = tilted(t, 0.15, 0.0);  // leaning right, standing on the left foot
    o.left_contact = true;
    return o;
  });
  const FootCorrection last = seen.back().second;
  EXPECT_LT(last.right_y_mm, 0.0);
  EXPECT_NEAR(last.left_y_mm, 0.0, 1e-12);

  BotTeacherOptions both = steady_teacher();
  both.stance_roll_share = 1.0;
  BotTeacher moves_both(both, 1);
  const auto seen_both = watch(moves_both, [](double t) {
    Observation o = tilted(t, 0.15, 0.0);
    o.left_contact = true;
    return o;
  });
  EXPECT_NEAR(seen_both.back().second.left_y_mm, seen_both.back().second.right_y_mm, 1e-12);
}

TEST(BotTeacher, TheUsualSwayOfAStepIsLeftAlone) {
  BotTeacher teacher(steady_teacher(), 1);
  const auto seen = watch(teacher, [](double t) { return tilted(t, 0.02, -0.02); });
  for (const auto& [t, c] : seen) EXPECT_TRUE(c.is_zero()) << t;
}

TEST(BotTeacher, ReactsOnlyAfterItsReactionDelay) {
  BotTeacherOptions options = steady_teacher();
  options.hands.reaction_delay_s = 0.3;
  BotTeacher teacher(options, 1);
  const auto seen = watch(teacher, [](double t) { return tilted(t, 0.2, 0.0); });
  for (const auto& [t, c] : seen) {
    if (t < 2.3 - 1e-6) {
      EXPECT_TRUE(c.is_zero()) << t;
    }
  }
  EXPECT_LT(seen.back().second.right_y_mm, 0.0);
  EXPECT_LT(teacher.wanted().right_y_mm, 0.0);
}

TEST(BotTeacher, IsDeterministicForASeedAndStartsAfreshOnReset) {
  auto run = [](BotTeacher& teacher) {
    std::vector<double> v;
    for (const auto& [t, c] : watch(teacher, [](double t) { return tilted(t, 0.1, 0.05); })) {
      for (double x : c.as_array()) v.push_back(x);
    }
    return v;
  };
  BotTeacher a(BotTeacherOptions{}, 5), b(BotTeacherOptions{}, 5), c(BotTeacherOptions{}, 6);
  const auto first = run(a);
  EXPECT_EQ(first, run(b));
  EXPECT_NE(first, run(c));
  a.reset(5);
  EXPECT_EQ(first, run(a));
}

TEST(BotTeacher, DescribesItselfAndRefusesBadOptions) {
  BotTeacher teacher;
  EXPECT_EQ(teacher.name(), "bot");
  bool has_gamma = false;
  for (const auto& [name, value] : teacher.parameters()) {
    if (name == "gamma_mm_per_rad") has_gamma = value == kPaperGamma_mm_per_rad;
  }
  EXPECT_TRUE(has_gamma);
  BotTeacherOptions bad;
  bad.roll_gain_mm_per_rad = -1;
  EXPECT_THROW(BotTeacher{bad}, InputError);
  bad = {};
  bad.gamma_mm_per_rad = 0;
  EXPECT_THROW(BotTeacher{bad}, InputError);
  bad = {};
  bad.hands.reaction_delay_s = -0.2;
  EXPECT_THROW(BotTeacher{bad}, InputError);
}

}  // namespace
}  // namespace gaitcoach
