#include "teacher_bot/bot_teacher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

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

// `upright_s` seconds upright (the teacher learns how the robot usually looks), then `scene(t)`
// for `scene_s`; returns the teacher's corrections during the scene.
template <typename Teacher>
auto watch_for(Teacher& teacher, double upright_s, double scene_s,
               const std::function<Observation(double)>& scene) {
  std::vector<std::pair<double, decltype(teacher.correct(Observation{}, 0.0))>> out;
  const int before = static_cast<int>(std::lround(upright_s / testing::kCycle_s));
  for (int k = 0; k < before; ++k)
    teacher.correct(upright(k * testing::kCycle_s), k * testing::kCycle_s);
  for (int k = 0; k * testing::kCycle_s <= scene_s + 1e-9; ++k) {
    const double t = before * testing::kCycle_s + k * testing::kCycle_s;
    out.push_back({t, teacher.correct(scene(t), t)});
  }
  return out;
}

template <typename Teacher>
auto watch(Teacher& teacher, const std::function<Observation(double)>& scene) {
  return watch_for(teacher, 2.0, 1.0, scene);
}

// The fast part of the rule alone, with steady hands.
BotTeacherOptions steady_teacher() {
  BotTeacherOptions o;
  o.roll_gain_mm_per_rad = o.pitch_gain_mm_per_rad = 260.0;
  o.lean_roll_gain_mm_per_rad = o.lean_pitch_gain_mm_per_rad = 0.0;
  o.hands.noise_rad = 0.0;
  return o;
}

// The default teacher (the lean trim alone) with steady hands.
BotTeacherOptions trimming_teacher() {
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

TEST(BotTeacher, TrimsBothFeetUnderALean) {
  struct Case {
    const char* what;
    double roll_rad, pitch_rad;
    double x_mm, y_mm;  // both feet
  };
  const BotTeacherOptions o = trimming_teacher();
  const double lean_rad = 0.03;
  const Case cases[] = {
      {"leaning forward", 0.0, lean_rad, o.lean_pitch_gain_mm_per_rad * lean_rad, 0.0},
      {"leaning back", 0.0, -lean_rad, -o.lean_pitch_gain_mm_per_rad * lean_rad, 0.0},
      {"leaning right", lean_rad, 0.0, 0.0, -o.lean_roll_gain_mm_per_rad * lean_rad},
      {"leaning left", -lean_rad, 0.0, 0.0, o.lean_roll_gain_mm_per_rad * lean_rad}};
  for (const Case& c : cases) {
    BotTeacher teacher(o, 1);
    // Upright past the reference window, then a steady lean for five lean time constants.
    const auto seen = watch_for(teacher, o.lean_reference_end_s + 1.0, 5.0 * o.lean_s,
                                [&](double t) { return tilted(t, c.roll_rad, c.pitch_rad); });
    const FootCorrection last = seen.back().second;
    // The lean is followed with a first-order lag: within 2 % after five time constants.
    const double tolerance_mm = 0.02 * std::max(std::abs(c.x_mm), std::abs(c.y_mm));
    EXPECT_NEAR(last.left_x_mm, c.x_mm, tolerance_mm) << c.what;
    EXPECT_NEAR(last.right_x_mm, c.x_mm, tolerance_mm) << c.what;
    EXPECT_NEAR(last.left_y_mm, c.y_mm, tolerance_mm) << c.what;
    EXPECT_NEAR(last.right_y_mm, c.y_mm, tolerance_mm) << c.what;
  }
}

TEST(BotTeacher, TheSwayOfTheStepsAveragesOutOfTheLean) {
  const BotTeacherOptions o = trimming_teacher();
  const double amplitude_rad = 0.04;
  auto largest_y = [&](const std::function<double(double)>& roll) {
    BotTeacher teacher(o, 1);
    double largest = 0.0;
    const double start_s = o.lean_reference_end_s + 1.0;
    for (const auto& [t, c] :
         watch_for(teacher, start_s, 8.0, [&](double t) { return tilted(t, roll(t), 0.0); })) {
      // Once settled: the last three seconds.
      if (t >= start_s + 5.0) largest = std::max(largest, std::abs(c.right_y_mm));
    }
    return largest;
  };
  // Side to side once a second, as the walk sways, against the same tilt held.
  const double sway =
      largest_y([&](double t) { return amplitude_rad * std::sin(2 * std::numbers::pi * t); });
  const double held = largest_y([&](double) { return amplitude_rad; });
  EXPECT_GT(held, 0.9 * o.lean_roll_gain_mm_per_rad * amplitude_rad);
  EXPECT_LT(sway, 0.2 * held);
}

TEST(BotTeacher, ALeanTheRobotHadFromTheStartIsNotTrimmed) {
  const BotTeacherOptions o = trimming_teacher();
  BotTeacher teacher(o, 1);
  // Walking bent forward from the first step: that is how this robot walks well.
  for (int k = 0; k * testing::kCycle_s < o.lean_reference_end_s + 5.0; ++k) {
    const double t = k * testing::kCycle_s;
    const FootCorrection c = teacher.correct(tilted(t, 0.02, 0.05), t);
    EXPECT_NEAR(c.left_x_mm, 0.0, 1e-9) << t;
    EXPECT_NEAR(c.right_y_mm, 0.0, 1e-9) << t;
  }
}

TEST(BotTeacher, ATeacherWhoWatchedTheWalkJudgesTheLeanAgainstIt) {
  // It watched the walk lean back 0.05 rad while going well. A run that starts upright and
  // then settles into that lean is trimmed at the start (upright is 0.05 rad forward of it),
  // not once it walks as it did; a run with the lean from its first seconds gets nothing.
  BotTeacherOptions o = trimming_teacher();
  SeenExecution watched;
  SeenTrial walked;
  walked.walking_s = 60.0;
  walked.walking_pitch_rad = -0.05;
  watched.trials = {walked};
  const auto tilt = know_walk(o, watched);
  ASSERT_TRUE(tilt.has_value());
  EXPECT_DOUBLE_EQ(o.lean_reference_pitch_rad, -0.05);
  EXPECT_DOUBLE_EQ(o.lean_reference_roll_rad, 0.0);

  BotTeacher teacher(o, 1);
  const double settle_s = o.lean_reference_end_s + 5.0 * o.lean_s;
  double upright_x_mm = 0.0;
  for (int k = 0; k * testing::kCycle_s < settle_s + 6.0 * o.lean_s; ++k) {
    const double t = k * testing::kCycle_s;
    const FootCorrection c = teacher.correct(tilted(t, 0.0, t < settle_s ? 0.0 : -0.05), t);
    // Knowing the walk, it need not take a reference first: it trims once off the start.
    if (t < o.lean_reference_start_s) {
      EXPECT_TRUE(c.is_zero()) << t;
    }
    if (std::abs(t - (o.lean_reference_end_s - 0.5)) < 1e-9) {
      EXPECT_NEAR(c.left_x_mm, o.lean_pitch_gain_mm_per_rad * 0.05, 0.5) << t;
    }
    if (t < settle_s) upright_x_mm = c.left_x_mm;
    if (t >= settle_s + 5.0 * o.lean_s) {
      EXPECT_NEAR(c.left_x_mm, 0.0, 0.5) << t;
    }
  }
  EXPECT_NEAR(upright_x_mm, o.lean_pitch_gain_mm_per_rad * 0.05, 0.5);

  // Without the watch, the same run's first seconds (upright) are the reference: the settled
  // lean back is trimmed.
  BotTeacher unwatched(trimming_teacher(), 1);
  FootCorrection last;
  for (int k = 0; k * testing::kCycle_s < settle_s + 6.0 * o.lean_s; ++k) {
    const double t = k * testing::kCycle_s;
    last = unwatched.correct(tilted(t, 0.0, t < settle_s ? 0.0 : -0.05), t);
  }
  EXPECT_NEAR(last.left_x_mm, -o.lean_pitch_gain_mm_per_rad * 0.05, 0.5);

  // A watch in which the walk never went well leaves the options alone.
  BotTeacherOptions untouched = trimming_teacher();
  EXPECT_FALSE(know_walk(untouched, SeenExecution{{SeenTrial{}}}).has_value());
  EXPECT_TRUE(std::isnan(untouched.lean_reference_pitch_rad));
}

TEST(BotTeacher, TrimsNothingBeforeItHasSeenTheRobotWalkWell) {
  const BotTeacherOptions o = trimming_teacher();
  BotTeacher teacher(o, 1);
  // Leaning more and more from the start: nothing to compare with until the reference is taken.
  for (int k = 0; k * testing::kCycle_s < o.lean_reference_end_s; ++k) {
    const double t = k * testing::kCycle_s;
    EXPECT_TRUE(teacher.correct(tilted(t, 0.01 * t, 0.01 * t), t).is_zero()) << t;
  }
}

TEST(BotTeacher, OptionsAreSetByTheirLoggedNames) {
  BotTeacherOptions o;
  set_bot_teacher_option(o, "lean_pitch_gain_mm_per_rad", -120.0);
  set_bot_teacher_option(o, "hand_noise_rad", 0.0);
  EXPECT_EQ(o.lean_pitch_gain_mm_per_rad, -120.0);
  EXPECT_EQ(o.hands.noise_rad, 0.0);
  // The lean references are NaN until known; known ones, to compare below.
  EXPECT_TRUE(std::isnan(o.lean_reference_pitch_rad));
  set_bot_teacher_option(o, "lean_reference_pitch_rad", -0.05);
  set_bot_teacher_option(o, "lean_reference_roll_rad", 0.01);
  // Every name either teacher logs can be set, and only that option changes; between them
  // they log every name there is.
  std::set<std::string> names;
  const auto check = [&](const auto& make) {
    const auto logged = make(o).parameters();
    for (std::size_t i = 0; i < logged.size(); ++i) {
      names.insert(logged[i].first);
      BotTeacherOptions copy = o;
      set_bot_teacher_option(copy, logged[i].first, logged[i].second + 0.5);
      const auto changed = make(copy).parameters();
      for (std::size_t k = 0; k < logged.size(); ++k) {
        EXPECT_EQ(changed[k].second, logged[k].second + (k == i ? 0.5 : 0.0))
            << "setting " << logged[i].first << ": " << logged[k].first;
      }
    }
  };
  check([](const BotTeacherOptions& options) { return BotTeacher(options, 1); });
  check([](const BotTeacherOptions& options) { return BotHipTeacher(options, 1); });
  const auto all = bot_teacher_option_names();
  EXPECT_EQ(names, std::set<std::string>(all.begin(), all.end()));
  try {
    set_bot_teacher_option(o, "lean_gain", 1.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'lean_gain'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lean_roll_gain_mm_per_rad"), std::string::npos);
  }
  // A negative lean gain reverses the trim.
  BotTeacherOptions reversed = trimming_teacher();
  reversed.lean_pitch_gain_mm_per_rad = -reversed.lean_pitch_gain_mm_per_rad;
  BotTeacher backwards(reversed, 1);
  const auto seen = watch_for(backwards, reversed.lean_reference_end_s + 1.0, 3.0,
                              [](double t) { return tilted(t, 0.0, 0.03); });
  EXPECT_LT(seen.back().second.left_x_mm, 0.0);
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
  bad = {};
  bad.lean_s = 0;
  EXPECT_THROW(BotTeacher{bad}, InputError);
  bad = {};
  bad.lean_reference_end_s = bad.lean_reference_start_s;
  EXPECT_THROW(BotTeacher{bad}, InputError);
  bad = {};
  bad.lean_roll_deadband_rad = -0.01;
  EXPECT_THROW(BotTeacher{bad}, InputError);
  bad = {};
  bad.lean_reference_pitch_rad = std::numeric_limits<double>::infinity();
  EXPECT_THROW(BotTeacher{bad}, InputError);
}

// The joints interface: the lean trim with steady hands.
BotTeacherOptions trimming_joint_teacher() {
  BotTeacherOptions o;
  o.hands.noise_rad = 0.0;
  return o;
}

TEST(BotHipTeacher, BendsBothHipsAgainstALean) {
  struct Case {
    const char* what;
    double roll_rad, pitch_rad;
    double hip_roll_rad, hip_pitch_rad;  // both legs
  };
  BotTeacherOptions o = trimming_joint_teacher();
  o.lean_pitch_joint_gain = 0.8;
  o.lean_roll_joint_gain = 1.5;
  const double lean_rad = 0.03;
  // A hip pitch (roll) raised with the foot planted turns the torso back about Y (X).
  const Case cases[] = {{"leaning forward", 0.0, lean_rad, 0.0, 0.8 * lean_rad},
                        {"leaning back", 0.0, -lean_rad, 0.0, -0.8 * lean_rad},
                        {"leaning right", lean_rad, 0.0, 1.5 * lean_rad, 0.0},
                        {"leaning left", -lean_rad, 0.0, -1.5 * lean_rad, 0.0}};
  for (const Case& c : cases) {
    BotHipTeacher teacher(o, 1);
    const auto seen = watch_for(teacher, o.lean_reference_end_s + 1.0, 5.0 * o.lean_s,
                                [&](double t) { return tilted(t, c.roll_rad, c.pitch_rad); });
    const HipCorrection last = seen.back().second;
    const double tolerance_rad =
        0.02 * std::max(std::abs(c.hip_roll_rad), std::abs(c.hip_pitch_rad));
    EXPECT_NEAR(last.left_roll_rad, c.hip_roll_rad, tolerance_rad) << c.what;
    EXPECT_NEAR(last.right_roll_rad, c.hip_roll_rad, tolerance_rad) << c.what;
    EXPECT_NEAR(last.left_pitch_rad, c.hip_pitch_rad, tolerance_rad) << c.what;
    EXPECT_NEAR(last.right_pitch_rad, c.hip_pitch_rad, tolerance_rad) << c.what;
    // Upright before the lean: nothing.
    EXPECT_TRUE(seen.front().second.is_zero()) << c.what;
  }
}

TEST(BotHipTeacher, TheHandlesReachAndNoiseAreInHandleRadians) {
  BotTeacherOptions o = trimming_joint_teacher();
  o.lean_pitch_joint_gain = 2.0;
  o.hands.range_rad = 0.6;
  // Each hip radian takes two radians of handle: the reach of 0.6 rad is 0.3 rad of hip.
  o.joint_rad_per_handle_rad = 0.5;
  BotHipTeacher teacher(o, 1);
  const auto seen = watch_for(teacher, o.lean_reference_end_s + 1.0, 5.0,
                              [](double t) { return tilted(t, 0.0, 0.25); });
  EXPECT_NEAR(teacher.wanted().left_pitch_rad, 0.5, 0.01);  // what the rule asked for
  EXPECT_NEAR(seen.back().second.left_pitch_rad, 0.3, 1e-9);
  EXPECT_NEAR(seen.back().second.right_pitch_rad, 0.3, 1e-9);

  // Noisy hands: the same noise in handle radians is half as much hip with this scale.
  const auto spread = [](double scale) {
    BotTeacherOptions noisy;
    noisy.joint_rad_per_handle_rad = scale;
    BotHipTeacher t(noisy, 3);
    double ss = 0.0;
    int n = 0;
    for (int k = 0; k < 5000; ++k) {
      const double c =
          t.correct(upright(k * testing::kCycle_s), k * testing::kCycle_s).left_roll_rad;
      ss += c * c;
      ++n;
    }
    return std::sqrt(ss / n);
  };
  EXPECT_NEAR(spread(0.5) / spread(1.0), 0.5, 1e-9);
}

TEST(BotHipTeacher, IsDeterministicDescribesItselfAndRefusesBadOptions) {
  auto run = [](BotHipTeacher& teacher) {
    std::vector<double> v;
    for (const auto& [t, c] : watch(teacher, [](double t) { return tilted(t, 0.1, 0.05); })) {
      for (double x : c.as_array()) v.push_back(x);
    }
    return v;
  };
  BotHipTeacher a(BotTeacherOptions{}, 5), b(BotTeacherOptions{}, 5), c(BotTeacherOptions{}, 6);
  const auto first = run(a);
  EXPECT_EQ(first, run(b));
  EXPECT_NE(first, run(c));
  a.reset(5);
  EXPECT_EQ(first, run(a));

  EXPECT_EQ(a.name(), "bot");
  std::set<std::string> logged;
  for (const auto& [name, value] : a.parameters()) logged.insert(name);
  EXPECT_TRUE(logged.count("lean_pitch_joint_gain"));
  EXPECT_TRUE(logged.count("hand_noise_rad"));
  EXPECT_FALSE(logged.count("gamma_mm_per_rad"));  // the feet interface's
  for (const auto& [name, value] : BotTeacher().parameters()) {
    EXPECT_NE(name, "lean_pitch_joint_gain");
  }

  const auto refused = [](BotTeacherOptions bad, const std::string& mentions) {
    try {
      BotHipTeacher{bad};
      ADD_FAILURE() << "accepted; expected a refusal naming " << mentions;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(mentions), std::string::npos) << e.what();
    }
  };
  BotTeacherOptions bad;
  bad.pitch_gain_mm_per_rad = 260.0;  // the fast part, in mm of foot
  refused(bad, "pitch_gain_mm_per_rad");
  bad = {};
  bad.lean_roll_joint_gain = std::numeric_limits<double>::infinity();
  refused(bad, "joint lean gains");
  bad = {};
  bad.joint_rad_per_handle_rad = 0.0;
  refused(bad, "joint_rad_per_handle_rad");
  bad = {};
  bad.lean_s = 0;
  refused(bad, "lean_s");
  bad = {};
  bad.hands.range_rad = 0;
  EXPECT_THROW(BotHipTeacher{bad}, InputError);
}

}  // namespace
}  // namespace gaitcoach
