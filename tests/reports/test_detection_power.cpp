#include "reports/detection_power.hpp"

#include <gtest/gtest.h>

#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// Shaped like an open-loop evaluation on the 11.3 m course: most trials fall somewhere between
// one and ten metres, a few finish.
StabilitySample reference() {
  StabilitySample s;
  for (int i = 0; i < 27; ++i) {
    s.distances_cm.push_back(100.0 + 35.0 * i + (i % 4) * 7.0);
    s.finished.push_back(false);
  }
  for (int i = 0; i < 3; ++i) {
    s.distances_cm.push_back(1130.0);
    s.finished.push_back(true);
  }
  return s;
}

PowerOptions quick(int trials = 30) {
  PowerOptions o;
  o.trials = trials;
  o.repetitions = 400;
  o.step_cm = 25.0;
  return o;
}

TEST(DetectionPower, NoDropIsRarelyFlagged) {
  PowerOptions o = quick();
  o.repetitions = 2000;
  o.step_cm = 2000.0;  // only the first grid points: drop 0 is what is measured here
  const PowerCurve curve = detection_power(reference(), o);
  // Resampling both sides from one population: flags are false alarms, about alpha at most.
  EXPECT_LE(curve.false_alarm_rate, 2.0 * o.alpha);
  EXPECT_DOUBLE_EQ(curve.points.front().drop_cm, 0.0);
  EXPECT_DOUBLE_EQ(curve.points.front().median_drop_cm, 0.0);
}

TEST(DetectionPower, RateGrowsWithTheDropUpToTheTarget) {
  const PowerCurve curve = detection_power(reference(), quick());
  ASSERT_GE(curve.points.size(), 3u);
  for (std::size_t i = 1; i < curve.points.size(); ++i) {
    EXPECT_GE(curve.points[i].detection_rate, curve.points[i - 1].detection_rate);
    EXPECT_GT(curve.points[i].drop_cm, curve.points[i - 1].drop_cm);
  }
  ASSERT_TRUE(curve.at_target.has_value());
  EXPECT_GE(curve.at_target->detection_rate, 0.9);
  EXPECT_LT(curve.points[curve.points.size() - 2].detection_rate, 0.9);
  EXPECT_LE(curve.at_target->drop_cm, curve.points.back().drop_cm);
  EXPECT_GT(curve.at_target->drop_cm, curve.points[curve.points.size() - 2].drop_cm);
  // The median is a fallen trial's distance: it drops by exactly the drop.
  EXPECT_NEAR(curve.at_target->median_drop_cm, curve.at_target->drop_cm, 1e-9);
  ASSERT_TRUE(curve.at_target->median_drop_percent.has_value());
  EXPECT_NEAR(*curve.at_target->median_drop_percent,
              100.0 * curve.at_target->median_drop_cm / curve.reference_median_cm, 1e-9);
}

TEST(DetectionPower, MoreTrialsDetectSmallerDrops) {
  const PowerCurve thirty = detection_power(reference(), quick(30));
  const PowerCurve ten = detection_power(reference(), quick(10));
  ASSERT_TRUE(thirty.at_target.has_value());
  // Ten trials reach the target later, if at all (a tenth of them finish and cannot drop).
  if (ten.at_target) {
    EXPECT_GT(ten.at_target->drop_cm, thirty.at_target->drop_cm);
  }
  // Where thirty trials first reach the target on the grid, ten are well below it.
  const std::size_t k = thirty.points.size() - 1;
  ASSERT_LT(k, ten.points.size());
  EXPECT_LT(ten.points[k].detection_rate, thirty.points[k].detection_rate - 0.2);
}

TEST(DetectionPower, SameSeedSameCurve) {
  const PowerCurve a = detection_power(reference(), quick());
  const PowerCurve b = detection_power(reference(), quick());
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].detection_rate, b.points[i].detection_rate);
  }
}

TEST(DetectionPower, BadInputThrows) {
  EXPECT_THROW(detection_power(StabilitySample{}), InputError);
  StabilitySample uneven = reference();
  uneven.finished.pop_back();
  EXPECT_THROW(detection_power(uneven), InputError);
  PowerOptions o = quick();
  o.alpha = 1.0;
  EXPECT_THROW(detection_power(reference(), o), InputError);
  o = quick();
  o.step_cm = 0.0;
  EXPECT_THROW(detection_power(reference(), o), InputError);
}

}  // namespace
}  // namespace gaitcoach
