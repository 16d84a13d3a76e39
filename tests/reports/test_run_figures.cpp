#include "reports/run_figures.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;

std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

std::string header_of(const std::string& csv) {
  return csv.substr(0, csv.find('\n'));
}

std::vector<TorsoPath> two_paths() {
  TorsoPath a{0, 11, true, {0.0, 0.5, 1.0}, {0.0, 20.0, 41.5}, {0.0, 1.5, -3.0}};
  TorsoPath b{1, 12, false, {0.0, 0.5, 1.0, 1.5}, {0.0, 30.0, 60.0, 100.0}, {0.0, -1.0, 0.5, 2.0}};
  return {a, b};
}

TEST(TorsoPathFigure, CsvHoldsEveryPointDrawn) {
  const auto paths = two_paths();
  FigureData d = torso_path_figure("open-loop", paths, 100.0, "paths");
  EXPECT_EQ(header_of(d.csv), "trial,seed,time_s,x_cm,y_cm,end,fell");
  const auto rows = rows_of(d.csv);
  ASSERT_EQ(rows.size(), 7u);
  std::size_t k = 0;
  for (const auto& p : paths) {
    for (std::size_t i = 0; i < p.x_cm.size(); ++i, ++k) {
      EXPECT_EQ(std::stoi(rows[k][0]), p.index);
      EXPECT_EQ(std::stoull(rows[k][1]), p.seed);
      EXPECT_DOUBLE_EQ(std::stod(rows[k][2]), p.time_s[i]);
      EXPECT_DOUBLE_EQ(std::stod(rows[k][3]), p.x_cm[i]);
      EXPECT_DOUBLE_EQ(std::stod(rows[k][4]), p.y_cm[i]);
      EXPECT_EQ(rows[k][5], i + 1 == p.x_cm.size() ? "1" : "0");
      EXPECT_EQ(rows[k][6], p.fell ? "1" : "0");
    }
  }
}

TEST(TorsoPathFigure, TheFallPointIsMarkedWhereTheTrialEnded) {
  const auto paths = two_paths();
  FigureData d = torso_path_figure("open-loop", paths, 100.0, "paths");
  const cv::Mat img = d.figure->render();
  const cv::Point fall = d.figure->axes().map().pixel(41.5, -3.0);
  // The fall cross is near-black (30, 30, 30); the path around it is in the policy colour.
  int dark = 0;
  for (int dy = -3; dy <= 3; ++dy) {
    for (int dx = -3; dx <= 3; ++dx) {
      const cv::Vec3b p = img.at<cv::Vec3b>(fall + cv::Point(dx, dy));
      if (p[0] < 90 && p[1] < 90 && p[2] < 90) ++dark;
    }
  }
  EXPECT_GE(dark, 5);
  bool labelled = false;
  for (const auto& t : d.figure->texts()) labelled |= t.text == "0";
  EXPECT_TRUE(labelled) << "the fall point carries its trial's index";
}

TEST(AdviceRoundsFigure, CsvIsTheRoundsAndEachAdviceIsWrittenBesideItsPoint) {
  std::vector<AdviceRoundPoint> rounds{{0, "", 0.0, "", 120.0, true},
                                       {1, "ScaleSwing", 0.8, "", 180.5, true},
                                       {2, "ChangeFeetDistance", 10.0, "mm", 150.0, false}};
  FigureData d = advice_rounds_figure(rounds, "rounds", 200.0);
  EXPECT_EQ(header_of(d.csv), "round,operator,value,unit,median_cm,kept");
  const auto rows = rows_of(d.csv);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1", "ScaleSwing", "0.8", "", "180.5", "1"}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"2", "ChangeFeetDistance", "10", "mm", "150", "0"}));
  d.figure->render();
  std::vector<std::string> texts;
  for (const auto& t : d.figure->texts()) texts.push_back(t.text);
  EXPECT_THAT(texts, ::testing::Contains("ScaleSwing 0.8"));
  EXPECT_THAT(texts, ::testing::Contains("ChangeFeetDistance 10 mm"));
  EXPECT_THAT(texts, ::testing::Contains("initial"));
  for (const auto& t : d.figure->texts()) {
    EXPECT_TRUE((cv::Rect(0, 0, 1000, 560) & t.rect_px) == t.rect_px) << t.text << " is clipped";
  }
}

TEST(AdviceRoundsFigure, ANaNMedianIsAnError) {
  std::vector<AdviceRoundPoint> rounds{{0, "", 0.0, "", std::nan(""), true}};
  EXPECT_THAT(testing::input_error_of([&] { advice_rounds_figure(rounds, "rounds"); }),
              HasSubstr("round 0: the median distance is not finite"));
}

TEST(DemonstrationFigure, PointsAreColouredByCycleQuarterAndThinnedAsTheCsvSays) {
  DemonstrationPoints p;
  p.T = 40;
  for (int i = 0; i < 100; ++i) {
    p.t.push_back(i % 40);
    p.acc_x_mps2.push_back(0.01 * i);
    p.acc_y_mps2.push_back(-0.01 * i);
    p.left_x_mm.push_back(i);
    p.left_y_mm.push_back(2 * i);
    p.right_x_mm.push_back(3 * i);
    p.right_y_mm.push_back(4 * i);
  }
  FigureData d = demonstration_figure(p, "demos", 50);
  const auto rows = rows_of(d.csv);
  ASSERT_EQ(rows.size(), 4u * 50u) << "every 2nd point, in each of the four panels";
  // The second panel: left Y correction against AccY, points 0, 2, 4, ...
  for (std::size_t k = 0; k < 50; ++k) {
    const auto& r = rows[50 + k];
    const int i = static_cast<int>(2 * k);
    EXPECT_EQ(r[0], "left foot Y correction");
    EXPECT_DOUBLE_EQ(std::stod(r[1]), -0.01 * i);
    EXPECT_DOUBLE_EQ(std::stod(r[2]), 2.0 * i);
    EXPECT_EQ(std::stoi(r[4]), (i % 40) / 10 + 1);
  }
  // The four quarters are four differently coloured series.
  const auto& ax = d.figure->axes(0);
  EXPECT_NE(ax.color_of("cycle 0-25%"), ax.color_of("cycle 75-100%"));
}

TEST(HipRollFigure, CsvHoldsBothCyclesAndTheColoursAreThePolicies) {
  HipRollCycles c;
  for (int t = 0; t < 4; ++t) {
    c.initial_timestep.push_back(t);
    c.initial_left_rad.push_back(0.1 * t);
    c.initial_right_rad.push_back(-0.1 * t);
  }
  for (int t = 0; t < 5; ++t) {
    c.advised_timestep.push_back(t);
    c.advised_left_rad.push_back(0.05 * t);
    c.advised_right_rad.push_back(-0.05 * t);
  }
  FigureData d = hip_roll_figure(c, "hip roll");
  const auto rows = rows_of(d.csv);
  ASSERT_EQ(rows.size(), 2u * (4u + 5u));
  EXPECT_EQ(rows[5], (std::vector<std::string>{"LHipRoll", "advised", "1", "0.05"}));
  EXPECT_EQ(d.figure->axes(0).color_of("initial"), plot::policy_color("open-loop"));
  EXPECT_EQ(d.figure->axes(1).color_of("advised"), plot::policy_color("advised"));
}

TEST(JointTrackingFigure, CsvHoldsCommandActualAndTheirDifference) {
  JointTrace j{"LAnkleRoll", {0.0, 0.02, 0.04}, {0.1, 0.2, 0.3}, {0.1, 0.15, 0.35}};
  FigureData d = joint_tracking_figure(j, "tracking");
  const auto rows = rows_of(d.csv);
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows[1][1], "command");
  EXPECT_DOUBLE_EQ(std::stod(rows[1][3]), 0.2);
  EXPECT_EQ(rows[4][1], "actual");
  EXPECT_DOUBLE_EQ(std::stod(rows[4][3]), 0.15);
  EXPECT_EQ(rows[7][1], "actual - command");
  EXPECT_NEAR(std::stod(rows[7][3]), -0.05, 1e-12);
  j.actual_rad[1] = std::nan("");
  EXPECT_THAT(testing::input_error_of([&] { joint_tracking_figure(j, "tracking"); }),
              HasSubstr("series 'actual': value 1 is not a finite number"));
}

TEST(AccelerometerFigure, PanelsShareOneScaleAndOneColourPerAxis) {
  AccelerometerTrace a{"a) stable walk", {0.0, 1.0}, {0.1, -0.1}, {0.2, -0.2}};
  AccelerometerTrace b{"b) starts losing balance", {5.0, 6.0}, {1.5, -2.0}, {0.3, 2.5}};
  FigureData d = accelerometer_figure({a, b}, "acc");
  d.figure->render();
  EXPECT_EQ(d.figure->axes(0).map().y_range().lo, d.figure->axes(1).map().y_range().lo);
  EXPECT_EQ(d.figure->axes(0).map().y_range().hi, d.figure->axes(1).map().y_range().hi);
  EXPECT_EQ(d.figure->axes(0).color_of("AccY"), d.figure->axes(1).color_of("AccY"));
  EXPECT_EQ(rows_of(d.csv).size(), 8u);
}

TEST(Annotate, TextStaysInsideThePlotAtTheEdges) {
  plot::Figure f("", 400, 300);
  plot::Axes& ax = f.axes();
  ax.line("a", {0.0, 1.0}, {0.0, 1.0});
  ax.annotate(1.0, 1.0, "a rather long note at the corner");
  f.render();
  const cv::Rect area = ax.map().plot_area();
  bool found = false;
  for (const auto& t : ax.texts()) {
    if (t.text.rfind("a rather", 0) != 0) continue;
    found = true;
    EXPECT_TRUE((area & t.rect_px) == t.rect_px) << "note leaves the plot area";
  }
  EXPECT_TRUE(found);
  EXPECT_THROW(ax.annotate(std::nan(""), 0.0, "x"), InputError);
}

}  // namespace
}  // namespace gaitcoach
