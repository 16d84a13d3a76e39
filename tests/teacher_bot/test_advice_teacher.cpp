#include "teacher_bot/advice_teacher.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

SeenTrial trial(double distance_m, SeenFall fall, double sway_m = 0.01, int stumbles = 0) {
  SeenTrial t;
  t.distance_m = distance_m;
  t.fell = fall != SeenFall::kNone;
  t.fall = fall;
  t.lateral_sway_m = sway_m;
  t.stumbles = stumbles;
  return t;
}

// Three trials, all falling the same way after `distance_m`.
SeenExecution all_fell(SeenFall fall, double distance_m, double sway_m, int stumbles = 0) {
  SeenExecution e;
  for (int i = 0; i < 3; ++i)
    e.trials.push_back(trial(distance_m + 0.1 * i, fall, sway_m, stumbles));
  return e;
}

AdviceChoice first_advice(const SeenExecution& seen) {
  AdviceTeacher teacher;
  teacher.start(seen);
  const auto a = teacher.advise();
  EXPECT_TRUE(a.has_value());
  return a.value_or(AdviceChoice{});
}

TEST(AdviceTeacher, SidewaysFallsWithLargeSwayGetLessSwing) {
  const AdviceTeacherOptions o;
  for (SeenFall side : {SeenFall::kLeft, SeenFall::kRight}) {
    const auto a = first_advice(all_fell(side, 2.0, 3 * o.large_sway_m));
    EXPECT_EQ(a.op, "ScaleSwing");
    EXPECT_LT(a.value, 1.0);
    EXPECT_GE(a.value, o.min_swing_factor);
    EXPECT_LE(a.value, o.max_swing_factor);
    EXPECT_FALSE(a.reason.empty());
  }
  // More sway, less swing (until the lower bound).
  const auto some = first_advice(all_fell(SeenFall::kLeft, 2.0, 1.1 * o.large_sway_m));
  const auto much = first_advice(all_fell(SeenFall::kLeft, 2.0, 1.3 * o.large_sway_m));
  EXPECT_LT(much.value, some.value);
}

TEST(AdviceTeacher, SidewaysFallsWithSmallSwayGetAWiderStance) {
  const AdviceTeacherOptions o;
  const auto a = first_advice(all_fell(SeenFall::kRight, 2.0, 0.5 * o.large_sway_m));
  EXPECT_EQ(a.op, "ChangeFeetDistance");
  EXPECT_GT(a.value, 0.0);
}

TEST(AdviceTeacher, FeetThatCatchGetAWiderStance) {
  const AdviceTeacherOptions o;
  const auto a = first_advice(all_fell(SeenFall::kForward, 2.0, 0.5 * o.large_sway_m, 2));
  EXPECT_EQ(a.op, "ChangeFeetDistance");
  EXPECT_GT(a.value, 0.0);
}

TEST(AdviceTeacher, PitchingForwardOrBackwardGetsTheArms) {
  const auto forward = first_advice(all_fell(SeenFall::kForward, 2.0, 0.005));
  EXPECT_EQ(forward.op, "SetArms");
  EXPECT_GT(forward.value, 0.0);
  const auto backward = first_advice(all_fell(SeenFall::kBackward, 2.0, 0.005));
  EXPECT_EQ(backward.op, "SetArms");
  EXPECT_LT(backward.value, 0.0);
}

TEST(AdviceTeacher, KeepsAdviceThatRaisesTheMedianDistance) {
  AdviceTeacher teacher;
  teacher.start(all_fell(SeenFall::kLeft, 2.0, 0.05));
  ASSERT_TRUE(teacher.advise());
  // Better, and still swaying more than large_sway_m (0.03 m).
  EXPECT_TRUE(teacher.judge(all_fell(SeenFall::kLeft, 3.0, 0.04)));
  EXPECT_DOUBLE_EQ(teacher.current_median_m(), 3.1);
  ASSERT_EQ(teacher.history().size(), 1u);
  EXPECT_TRUE(teacher.history()[0].kept);
  EXPECT_DOUBLE_EQ(teacher.history()[0].median_before_m, 2.1);
  EXPECT_DOUBLE_EQ(teacher.history()[0].median_after_m, 3.1);
  // Advice on the improved cycle may be the same operator again.
  const auto next = teacher.advise();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->op, "ScaleSwing");
}

TEST(AdviceTeacher, AdviceThatDidNotHelpIsDroppedAndTheNextOperatorTried) {
  AdviceTeacher teacher;
  const auto seen = all_fell(SeenFall::kLeft, 2.0, 0.05);
  teacher.start(seen);
  EXPECT_EQ(teacher.advise()->op, "ScaleSwing");
  EXPECT_FALSE(teacher.judge(all_fell(SeenFall::kLeft, 1.5, 0.04)));
  EXPECT_DOUBLE_EQ(teacher.current_median_m(), 2.1);
  const auto next = teacher.advise();
  ASSERT_TRUE(next);
  EXPECT_NE(next->op, "ScaleSwing");
}

TEST(AdviceTeacher, StopsWhenAdviceNoLongerHelps) {
  AdviceTeacherOptions o;
  o.patience = 2;
  AdviceTeacher teacher(o);
  teacher.start(all_fell(SeenFall::kLeft, 2.0, 0.05));
  int rounds = 0;
  while (auto a = teacher.advise()) {
    teacher.judge(all_fell(SeenFall::kLeft, 1.0, 0.05));
    ASSERT_LT(++rounds, 100);
  }
  EXPECT_EQ(rounds, 2);
  EXPECT_TRUE(teacher.stopped());
  EXPECT_FALSE(teacher.stop_reason().empty());
  EXPECT_DOUBLE_EQ(teacher.current_median_m(), 2.1);
}

TEST(AdviceTeacher, StopsAfterTriedEveryFittingOperatorOrTheRoundLimit) {
  AdviceTeacherOptions patient;
  patient.patience = 100;
  AdviceTeacher exhausts(patient);
  exhausts.start(all_fell(SeenFall::kForward, 2.0, 0.005));
  int rounds = 0;
  while (exhausts.advise()) {
    exhausts.judge(all_fell(SeenFall::kForward, 1.0, 0.005));
    ASSERT_LT(++rounds, 100);
  }
  EXPECT_EQ(rounds, 3);  // both arms directions and a wider stance

  AdviceTeacherOptions limited;
  limited.max_rounds = 4;
  AdviceTeacher improving(limited);
  improving.start(all_fell(SeenFall::kLeft, 1.0, 0.05));
  rounds = 0;
  while (improving.advise()) {
    improving.judge(all_fell(SeenFall::kLeft, 1.0 + ++rounds, 0.05));
    ASSERT_LT(rounds, 100);
  }
  EXPECT_EQ(rounds, 4);
  EXPECT_EQ(improving.rounds(), 4);
}

TEST(AdviceTeacher, NothingToAdviseWhenNoTrialFell) {
  AdviceTeacher teacher;
  SeenExecution fine;
  fine.trials = {trial(11.3, SeenFall::kNone), trial(11.3, SeenFall::kNone)};
  teacher.start(fine);
  EXPECT_FALSE(teacher.advise());
  EXPECT_TRUE(teacher.stopped());
}

TEST(AdviceTeacher, IsDeterministic) {
  auto session = [] {
    AdviceTeacher teacher;
    teacher.start(all_fell(SeenFall::kRight, 2.0, 0.04));
    double d = 2.0;
    std::vector<std::pair<std::string, double>> said;
    while (auto a = teacher.advise()) {
      said.push_back({a->op, a->value});
      d += a->op == "ChangeFeetDistance" ? 0.5 : -0.5;
      teacher.judge(all_fell(SeenFall::kRight, d, 0.015));
    }
    return said;
  };
  const auto first = session();
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, session());
}

TEST(AdviceTeacher, RefusesMisuseAndBadOptions) {
  AdviceTeacher teacher;
  EXPECT_THROW(teacher.advise(), std::logic_error);
  EXPECT_THROW(teacher.start(SeenExecution{}), InputError);
  teacher.start(all_fell(SeenFall::kLeft, 2.0, 0.05));
  EXPECT_THROW(teacher.judge(all_fell(SeenFall::kLeft, 2.0, 0.05)), std::logic_error);
  AdviceTeacherOptions bad;
  bad.max_swing_factor = 1.5;
  EXPECT_THROW(AdviceTeacher{bad}, InputError);
  bad = {};
  bad.patience = 0;
  EXPECT_THROW(AdviceTeacher{bad}, InputError);
}

}  // namespace
}  // namespace gaitcoach
