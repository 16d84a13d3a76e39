#include "controller/advice/advice_operators.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "controller/policy/closed_loop.hpp"
#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::synthetic_walk_cycle;

double mean_of(const WalkCycle& c, Joint j) {
  double m = 0;
  for (const auto& q : c.commands) m += q[j];
  return m / c.T();
}

TEST(Advice, ScaleSwingScalesTheHipRollsAboutTheirMeanAndLeavesTheRest) {
  const WalkCycle wc = synthetic_walk_cycle();
  const WalkCycle half = apply(wc, ScaleSwing(0.5));
  ASSERT_EQ(half.T(), wc.T());
  EXPECT_EQ(half.timestep_s, wc.timestep_s);
  for (Joint j : {LHipRoll, RHipRoll}) {
    const double mean = mean_of(wc, j);
    EXPECT_NEAR(mean_of(half, j), mean, 1e-12);
    double swing_before = 0, swing_after = 0;
    for (int t = 0; t < wc.T(); ++t) {
      EXPECT_NEAR(half.at(t)[j] - mean, 0.5 * (wc.at(t)[j] - mean), 1e-12) << joint_name(j) << t;
      swing_before = std::max(swing_before, std::abs(wc.at(t)[j] - mean));
      swing_after = std::max(swing_after, std::abs(half.at(t)[j] - mean));
    }
    EXPECT_GT(swing_before, 0.01) << "the test cycle must swing";
    EXPECT_NEAR(swing_after, 0.5 * swing_before, 1e-12);
  }
  for (int t = 0; t < wc.T(); ++t) {
    for (const auto& info : joint_table()) {
      if (info.joint == LHipRoll || info.joint == RHipRoll) continue;
      EXPECT_EQ(half.at(t)[info.joint], wc.at(t)[info.joint]) << info.name;
    }
  }
}

TEST(Advice, ScaleSwingZeroHoldsTheMeanAndOneChangesNothing) {
  const WalkCycle wc = synthetic_walk_cycle();
  const WalkCycle none = scale_swing(wc, 0.0);
  const WalkCycle all = scale_swing(wc, 1.0);
  for (int t = 0; t < wc.T(); ++t) {
    EXPECT_NEAR(none.at(t)[LHipRoll], mean_of(wc, LHipRoll), 1e-12);
    EXPECT_NEAR(none.at(t)[RHipRoll], mean_of(wc, RHipRoll), 1e-12);
    EXPECT_NEAR(all.at(t)[LHipRoll], wc.at(t)[LHipRoll], 1e-12);
  }
}

TEST(Advice, ChangeFeetDistanceMovesTheSolesApartByDAtEveryTimestep) {
  const WalkCycle wc = synthetic_walk_cycle();
  const NaoKinematics& kin = nao_kinematics();
  for (double d_mm : {20.0, -12.0}) {
    const WalkCycle wider = apply(wc, ChangeFeetDistance(d_mm));
    for (int t = 0; t < wc.T(); ++t) {
      const FeetPositions before = forwardKine(kin, wc.at(t));
      const FeetPositions after = forwardKine(kin, wider.at(t));
      const double gap_before_mm =
          1e3 * (before.left.translation().y() - before.right.translation().y());
      const double gap_after_mm =
          1e3 * (after.left.translation().y() - after.right.translation().y());
      EXPECT_NEAR(gap_after_mm - gap_before_mm, d_mm, 1e-3) << "t = " << t;
      // Each foot takes half, outward; nothing else of the soles moves.
      EXPECT_NEAR(1e3 * (after.left.translation().y() - before.left.translation().y()), d_mm / 2,
                  1e-3);
      EXPECT_NEAR(1e3 * (after.right.translation().y() - before.right.translation().y()), -d_mm / 2,
                  1e-3);
      for (int axis : {0, 2}) {
        EXPECT_NEAR(after.left.translation()(axis), before.left.translation()(axis), 1e-6);
        EXPECT_NEAR(after.right.translation()(axis), before.right.translation()(axis), 1e-6);
      }
      // The sole stays flat (HipYawPitch held: its heading about the normal is what the leg
      // allows, so only the normal is compared).
      const Eigen::Vector3d n0 = before.left.linear().col(2), n1 = after.left.linear().col(2);
      EXPECT_NEAR(std::acos(std::min(1.0, n0.dot(n1))), 0.0, 1e-5);
      EXPECT_EQ(wider.at(t)[LShoulderRoll], wc.at(t)[LShoulderRoll]);
      EXPECT_EQ(wider.at(t)[LHipYawPitch], wc.at(t)[LHipYawPitch]);
    }
  }
}

TEST(Advice, SetArmsRaisesBothArmsOutwardInTheYZPlane) {
  const WalkCycle wc = synthetic_walk_cycle();
  const WalkCycle raised = apply(wc, SetArms(0.3));
  const NaoKinematics& kin = nao_kinematics();
  for (int t = 0; t < wc.T(); ++t) {
    EXPECT_NEAR(raised.at(t)[LShoulderRoll], wc.at(t)[LShoulderRoll] + 0.3, 1e-12);
    EXPECT_NEAR(raised.at(t)[RShoulderRoll], wc.at(t)[RShoulderRoll] - 0.3, 1e-12);
    const Eigen::Vector3d l0 =
        kin.arm_fk(Side::kLeft, read_arm_angles(wc.at(t), Side::kLeft)).translation();
    const Eigen::Vector3d l1 =
        kin.arm_fk(Side::kLeft, read_arm_angles(raised.at(t), Side::kLeft)).translation();
    const Eigen::Vector3d r0 =
        kin.arm_fk(Side::kRight, read_arm_angles(wc.at(t), Side::kRight)).translation();
    const Eigen::Vector3d r1 =
        kin.arm_fk(Side::kRight, read_arm_angles(raised.at(t), Side::kRight)).translation();
    EXPECT_GT(l1.y(), l0.y() + 0.01);  // outward
    EXPECT_LT(r1.y(), r0.y() - 0.01);
    EXPECT_GT(l1.z(), l0.z());  // and up
    EXPECT_GT(r1.z(), r0.z());
    for (const auto& info : joint_table()) {
      if (info.joint == LShoulderRoll || info.joint == RShoulderRoll) continue;
      EXPECT_EQ(raised.at(t)[info.joint], wc.at(t)[info.joint]);
    }
  }
}

TEST(Advice, SetArmsClampsToTheShoulderRollLimits) {
  const WalkCycle wc = synthetic_walk_cycle();
  const WalkCycle high = set_arms(wc, 2.5);
  const WalkCycle low = set_arms(wc, -2.5);
  for (int t = 0; t < wc.T(); ++t) {
    EXPECT_EQ(high.at(t)[LShoulderRoll], joint_info(LShoulderRoll).upper_rad);
    EXPECT_EQ(high.at(t)[RShoulderRoll], joint_info(RShoulderRoll).lower_rad);
    EXPECT_EQ(low.at(t)[LShoulderRoll], joint_info(LShoulderRoll).lower_rad);
    EXPECT_EQ(low.at(t)[RShoulderRoll], joint_info(RShoulderRoll).upper_rad);
  }
}

TEST(Advice, AListIsAppliedInOrderAndTheInputIsLeftAlone) {
  const WalkCycle wc = synthetic_walk_cycle();
  const WalkCycle copy = wc;
  const std::vector<Advice> advice{ScaleSwing(0.7), ChangeFeetDistance(10), SetArms(0.1)};
  const WalkCycle by_list = apply_all(wc, advice);
  const WalkCycle by_hand =
      set_arms(change_feet_distance(nao_kinematics(), scale_swing(wc, 0.7), 10), 0.1);
  for (int t = 0; t < wc.T(); ++t) {
    EXPECT_EQ(by_list.at(t), by_hand.at(t));
    EXPECT_EQ(wc.at(t), copy.at(t));
  }
}

TEST(Advice, BadValuesAreRefusedWithTheOperatorNamed) {
  const WalkCycle wc = synthetic_walk_cycle();
  for (double f : {-0.1, 1.01, double(NAN), double(INFINITY)}) {
    try {
      apply(wc, ScaleSwing(f));
      FAIL() << "accepted f = " << f;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("ScaleSwing"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(apply(wc, ChangeFeetDistance(NAN)), InputError);
  EXPECT_THROW(apply(wc, ChangeFeetDistance(500)), InputError);
  EXPECT_THROW(apply(wc, SetArms(NAN)), InputError);
  EXPECT_THROW(apply(wc, SetArms(-INFINITY)), InputError);
  EXPECT_THROW(apply(WalkCycle{}, ScaleSwing(0.5)), InputError);
}

TEST(Advice, JsonLogsEachOperatorWithItsValueAndReadsBack) {
  const std::vector<Advice> advice{ScaleSwing(0.8), ChangeFeetDistance(-15), SetArms(0.25)};
  const nlohmann::json j = to_json(advice);
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j[0]["operator"], "ScaleSwing");
  EXPECT_EQ(j[1]["operator"], "ChangeFeetDistance");
  EXPECT_EQ(j[1]["unit"], "mm");
  EXPECT_EQ(j[2]["value"], 0.25);
  const auto back = advice_list_from_json(nlohmann::json::parse(j.dump()), "advice.json");
  ASSERT_EQ(back.size(), advice.size());
  for (std::size_t i = 0; i < advice.size(); ++i) {
    EXPECT_EQ(back[i].op, advice[i].op);
    EXPECT_EQ(back[i].value, advice[i].value);
  }
  const auto bad = [](const std::string& text) {
    try {
      advice_list_from_json(nlohmann::json::parse(text), "advice.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(bad(R"([{"operator": "Jump", "value": 1}])").find("unknown advice operator 'Jump'"),
            std::string::npos);
  EXPECT_NE(bad(R"([{"operator": "SetArms"}])").find("advice.json[0]"), std::string::npos);
  EXPECT_NE(
      bad(R"([{"operator": "ScaleSwing", "value": 0.5}, {"operator": "ScaleSwing", "value": 3}])")
          .find("advice.json[1]"),
      std::string::npos);
  EXPECT_NE(bad(R"({"operator": "ScaleSwing"})").find("array"), std::string::npos);
}

}  // namespace
}  // namespace gaitcoach
