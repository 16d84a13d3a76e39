#include "teacher_bot/seen_trial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// A robot walking forward at 0.1 m/s, swaying sideways with `sway_m` at 1 Hz and stepping
// every half second: each foot is off the floor for 0.2 s of every second.
Observation walking(double t, double sway_m) {
  Observation o;
  o.time_s = t;
  o.torso_position_m = {0.1 * t, sway_m * std::sin(2 * std::numbers::pi * t), 0.3};
  const double phase = std::fmod(t, 1.0);
  o.left_contact = !(phase >= 0.1 && phase < 0.3);
  o.right_contact = !(phase >= 0.6 && phase < 0.8);
  // Each foot moves on in the middle of its swing.
  o.left_sole_m = {0.1 * std::floor(t + 0.8), 0.05, 0};
  o.right_sole_m = {0.1 * std::floor(t + 0.3), -0.05, 0};
  return o;
}

TEST(TrialWatcher, SeesDistanceAndSwayOfAnOrdinaryWalk) {
  TrialWatcher watcher;
  for (int k = 0; k <= 500; ++k) watcher.see(walking(k * testing::kCycle_s, 0.03));
  const SeenTrial t = watcher.summary();
  EXPECT_NEAR(t.distance_m, 1.0, 1e-9);
  EXPECT_FALSE(t.fell);
  EXPECT_EQ(t.fall, SeenFall::kNone);
  EXPECT_NEAR(t.lateral_sway_m, 0.03, 0.003);
  EXPECT_NEAR(t.pitch_sway_rad, 0.0, 1e-12);
  EXPECT_EQ(t.stumbles, 0);
}

TEST(TrialWatcher, ASwingFootThatTouchesForAnInstantIsAStumble) {
  TrialWatcher watcher;
  for (int k = 0; k <= 250; ++k) {
    Observation o = walking(k * testing::kCycle_s, 0.01);
    if (k == 110) o.left_contact = true;  // t = 2.2 s, mid-swing of the left foot
    watcher.see(o);
  }
  EXPECT_EQ(watcher.summary().stumbles, 1);
}

TEST(TrialWatcher, AFootDraggingOnTheFloorIsAStumble) {
  TrialWatcher watcher;
  for (int k = 0; k <= 250; ++k) {
    Observation o = walking(k * testing::kCycle_s, 0.01);
    if (k >= 150 && k < 160) o.right_sole_m.x() += 0.5 * (k - 150) * testing::kCycle_s;  // 0.5 m/s
    watcher.see(o);
  }
  EXPECT_EQ(watcher.summary().stumbles, 1);
}

TEST(TrialWatcher, SeesWhichWayTheRobotWentDown) {
  struct Case {
    Eigen::Vector3d axis;
    double angle_rad;
    SeenFall expected;
  };
  const Case cases[] = {{Eigen::Vector3d::UnitX(), 1.2, SeenFall::kRight},
                        {Eigen::Vector3d::UnitX(), -1.2, SeenFall::kLeft},
                        {Eigen::Vector3d::UnitY(), 1.2, SeenFall::kForward},
                        {Eigen::Vector3d::UnitY(), -1.2, SeenFall::kBackward}};
  for (const Case& c : cases) {
    TrialWatcher watcher;
    for (int k = 0; k < 100; ++k) watcher.see(walking(k * testing::kCycle_s, 0.01));
    Observation down = walking(100 * testing::kCycle_s, 0.01);
    down.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(c.angle_rad, c.axis));
    down.fallen = true;
    watcher.see(down);
    watcher.see(walking(101 * testing::kCycle_s, 0.01));  // after the fall nothing counts
    const SeenTrial t = watcher.summary();
    EXPECT_TRUE(t.fell);
    EXPECT_EQ(t.fall, c.expected) << to_string(c.expected);
    EXPECT_NEAR(t.distance_m, 0.2, 1e-9);
  }
}

TEST(TrialWatcher, RemembersHowTheWalkLookedWhileItWentWell) {
  // 2 s of the start bent forward, 8 s walking leaning back 0.05 rad and rolled 0.01 rad, then
  // 1.5 s tipping over backwards and down: only the 8 s, less their last half second (within
  // 2 s of the fall), make the walking posture.
  TrialWatcher watcher;
  const int walk_end = 500, fall_at = 575;
  for (int k = 0; k <= fall_at; ++k) {
    Observation o = walking(k * testing::kCycle_s, 0.01);
    o.torso_pitch_rad = k < 100 ? 0.1 : (k < walk_end ? -0.05 : -0.05 - 0.003 * (k - walk_end));
    o.torso_roll_rad = k < 100 ? 0.0 : 0.01;
    o.fallen = k == fall_at;
    watcher.see(o);
  }
  const SeenTrial t = watcher.summary();
  EXPECT_TRUE(t.fell);
  EXPECT_NEAR(t.walking_s, 7.5, 0.26);
  EXPECT_NEAR(t.walking_pitch_rad, -0.05, 1e-9);
  EXPECT_NEAR(t.walking_roll_rad, 0.01, 1e-9);

  // A trial that fell before it had settled walked well for no time.
  TrialWatcher early;
  for (int k = 0; k <= 150; ++k) {
    Observation o = walking(k * testing::kCycle_s, 0.01);
    o.fallen = k == 150;
    early.see(o);
  }
  EXPECT_EQ(early.summary().walking_s, 0.0);
}

TEST(SeenExecution, TheWalkingTiltWeighsEachTrialByItsWalkingTime) {
  SeenExecution e;
  EXPECT_FALSE(e.walking_tilt().has_value());
  SeenTrial a, b, none;
  a.walking_s = 30.0;
  a.walking_pitch_rad = -0.06;
  a.walking_roll_rad = 0.01;
  b.walking_s = 10.0;
  b.walking_pitch_rad = 0.02;
  b.walking_roll_rad = -0.01;
  none.walking_pitch_rad = 1.0;  // walked well for no time: does not count
  e.trials = {none};
  EXPECT_FALSE(e.walking_tilt().has_value());
  e.trials = {a, b, none};
  const auto tilt = e.walking_tilt();
  ASSERT_TRUE(tilt.has_value());
  EXPECT_NEAR(tilt->pitch_rad, -0.04, 1e-12);
  EXPECT_NEAR(tilt->roll_rad, 0.005, 1e-12);
  EXPECT_NEAR(tilt->seconds, 40.0, 1e-12);
}

TEST(SeenExecution, MedianDistance) {
  SeenExecution e;
  EXPECT_THROW(e.median_distance_m(), InputError);
  for (double d : {3.0, 1.0, 2.0}) e.trials.push_back(SeenTrial{d});
  EXPECT_DOUBLE_EQ(e.median_distance_m(), 2.0);
  e.trials.push_back(SeenTrial{10.0});
  EXPECT_DOUBLE_EQ(e.median_distance_m(), 2.5);
}

}  // namespace
}  // namespace gaitcoach
