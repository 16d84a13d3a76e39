// Whole-cycle selection, the stand-in for the person who chose the papers' good examples by eye:
// a cycle of demonstration is kept when its corrections were followed by the readings coming
// back toward the stable walk.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "controller/demonstration/demonstration_set.hpp"
#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr int kSelectionT = 10;
constexpr double kTimestep_s = 0.02;

// One stretch of a run: a whole cycle whose AccX stands `deviation_sigma` standard deviations
// off the model, with correction `correction_mm` on the left foot's X.
struct CycleSpec {
  double deviation_sigma;
  double correction_mm;
};

// A run of whole cycles on the model of synthetic_sensor_model(kSelectionT, 0.5).
void add_run(DemonstrationSet& set, const SensorModel& model, int run,
             const std::vector<CycleSpec>& cycles, double fall_s = kNoFall) {
  int k = 0;
  for (const CycleSpec& c : cycles) {
    for (int t = 0; t < kSelectionT; ++t, ++k) {
      Demonstration d;
      d.t = t;
      const auto& mu = model.mean[static_cast<std::size_t>(t)];
      const auto& sigma = model.sigma[static_cast<std::size_t>(t)];
      d.sensors = {mu[kAccX] + c.deviation_sigma * sigma[kAccX], mu[kAccY]};
      d.raw = d.sensors;
      d.correction = {c.correction_mm, 0.0, 0.0, 0.0};
      d.run = run;
      d.time_s = k * kTimestep_s;
      d.time_to_fall_s = std::isfinite(fall_s) ? fall_s - d.time_s : kNoFall;
      set.points.push_back(d);
    }
  }
}

TEST(CycleSelection, KeepsTheCyclesThatRecoverAndDropsTheOthers) {
  const SensorModel model = testing::synthetic_sensor_model(kSelectionT, 0.5);
  DemonstrationSet set;
  add_run(set, model, 0,
          {
              {3.0, 5.0},  // 0: corrected off the walk, the next cycle nearer: kept
              {1.5, 5.0},  // 1: the next cycle is further off again: no recovery
              {3.0, 0.0},  // 2: off the walk, but nobody corrected: nothing to learn
              {1.2, 4.0},  // 3: the next cycle nearer: kept
              {0.5, 2.0},  // 4: corrected on the stable walk: near the mean
              {1.5, 2.0},  // 5: the run's last cycle, nothing after it to judge by
          });
  // A run that falls 0.52 s after its first cycle ends: neither cycle's recovery is one.
  add_run(set, model, 1, {{3.0, 5.0}, {1.0, 5.0}}, 0.7);

  SelectionOptions o;
  ASSERT_EQ(o.rule, SelectionRule::kCycles) << "whole cycles are the default";
  const Selection s = select_good_examples(set, model, kTimestep_s, o);
  ASSERT_EQ(s.kept.size(), 2u * kSelectionT);
  for (int i = 0; i < kSelectionT; ++i) {
    EXPECT_EQ(s.kept.points[static_cast<std::size_t>(i)].time_s,
              set.points[static_cast<std::size_t>(i)].time_s);
    EXPECT_EQ(s.kept.points[static_cast<std::size_t>(kSelectionT + i)].time_s,
              set.points[static_cast<std::size_t>(3 * kSelectionT + i)].time_s);
  }
  EXPECT_EQ(s.report.rule, "cycles");
  EXPECT_EQ(s.report.cycles, 8u);
  EXPECT_EQ(s.report.cycles_kept, 2u);
  EXPECT_EQ(s.report.no_recovery, 1u * kSelectionT);
  EXPECT_EQ(s.report.zero_correction, 1u * kSelectionT);
  EXPECT_EQ(s.report.near_mean, 1u * kSelectionT);
  EXPECT_EQ(s.report.unjudged, 1u * kSelectionT);
  EXPECT_EQ(s.report.before_fall, 2u * kSelectionT);
  EXPECT_EQ(s.report.total, set.size());
  const auto j = s.report.to_json();
  EXPECT_EQ(j["cycles_kept"], 2);
}

TEST(CycleSelection, ThePointRulesRemainAnOption) {
  const SensorModel model = testing::synthetic_sensor_model(kSelectionT, 0.5);
  DemonstrationSet set;
  add_run(set, model, 0, {{3.0, 5.0}, {1.5, 5.0}, {3.0, 5.0}, {1.0, 5.0}});
  SelectionOptions points;
  points.rule = SelectionRule::kPoints;
  const Selection p = select_good_examples(set, model, kTimestep_s, points);
  EXPECT_EQ(p.report.rule, "points");
  EXPECT_EQ(p.report.cycles, 0u);
  const Selection c = select_good_examples(set, model, kTimestep_s, SelectionOptions{});
  // The point rules judge each point a quarter cycle ahead, the cycle rule each cycle by the
  // next: they keep different sets of the same demonstration.
  EXPECT_NE(p.kept.size(), c.kept.size());
  EXPECT_EQ(to_json(points)["rule"], "points");
}

TEST(CycleSelection, ReSmoothingTheRawReadingsGivesTheRunningMeanOfEachRun) {
  DemonstrationSet set;
  for (int run = 0; run < 2; ++run) {
    for (int k = 0; k < 6; ++k) {
      Demonstration d;
      d.t = k % kSelectionT;
      d.run = run;
      d.time_s = k * kTimestep_s;
      d.raw = {static_cast<double>(k + 10 * run), -static_cast<double>(k)};
      d.sensors = {NAN, NAN};
      set.points.push_back(d);
    }
  }
  const DemonstrationSet s = resmoothed(set, 3);
  ASSERT_EQ(s.size(), set.size());
  // Run 1 starts again: its first mean is its first reading.
  EXPECT_DOUBLE_EQ(s.points[6].sensors[0], 10.0);
  EXPECT_DOUBLE_EQ(s.points[1].sensors[0], 0.5);
  EXPECT_DOUBLE_EQ(s.points[5].sensors[0], 4.0);
  EXPECT_DOUBLE_EQ(s.points[5].sensors[1], -4.0);
  EXPECT_DOUBLE_EQ(s.points[11].sensors[0], 14.0);
  set.points[2].raw[0] = NAN;
  EXPECT_THROW(resmoothed(set, 3), InputError);
}

}  // namespace
}  // namespace gaitcoach
