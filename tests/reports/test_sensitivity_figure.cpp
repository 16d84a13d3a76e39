#include "reports/sensitivity_figure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

std::vector<SensitivitySeries> two_sources() {
  return {
      {"servo", {0, 0.5, 1, 2}, {900, 700, 400, 100}, {800, 600, 300, 80}, {1000, 800, 500, 150}},
      // Given out of order: drawn in order of scale.
      {"pushes", {2, 0, 1}, {600, 1130, 1000}, {500, 1130, 900}, {700, 1130, 1130}}};
}

TEST(SensitivityFigure, CsvHoldsTheTrueScalesInOrderPerSource) {
  const FigureData data = sensitivity_figure(two_sources());
  const auto rows = testing::lines(data.csv);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0], "source,scale,median_cm,q25_cm,q75_cm");
  EXPECT_EQ(rows[1], "servo,0,900,800,1000");
  EXPECT_EQ(rows[4], "servo,2,100,80,150");
  EXPECT_EQ(rows[5], "pushes,0,1130,1130,1130");
  EXPECT_EQ(rows[7], "pushes,2,600,500,700");
}

TEST(SensitivityFigure, EachSourceHasItsColourAndALegendAndEveryTextFits) {
  SensitivityFigureOptions options;
  options.course_cm = 1130;
  options.subtitle = "open-loop playback, 10 trials per point";
  FigureData data = sensitivity_figure(two_sources(), options);
  const cv::Mat image = data.figure->render();
  const plot::Axes& ax = data.figure->axes();
  EXPECT_NE(ax.color_of("servo"), ax.color_of("pushes"));
  EXPECT_TRUE(ax.legend_rect().has_value());
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  for (const auto& t : data.figure->texts()) {
    EXPECT_EQ((t.rect_px & bounds), t.rect_px) << t.text;
  }
  // The course end and the quartiles fit: the y axis reaches 1130 cm.
  EXPECT_GE(ax.map().y_range().hi, 1130.0);
  EXPECT_LE(ax.map().y_range().lo, 0.0);
  // Every scale is inside the x axis, the shifted points too.
  EXPECT_LE(ax.map().x_range().lo, 0.0);
  EXPECT_GE(ax.map().x_range().hi, 2.0);
}

TEST(SensitivityFigure, OneSourceIsNamedInTheTitle) {
  SensitivityFigureOptions options;
  options.subtitle = "3 trials per point";
  FigureData data = sensitivity_figure({two_sources().front()}, options);
  data.figure->render();
  EXPECT_EQ(data.figure->axes().title(), "servo: 3 trials per point");
}

TEST(SensitivityFigure, RefusesNothingMismatchedOrNonFinite) {
  EXPECT_THROW(sensitivity_figure({}), InputError);
  auto short_median = two_sources();
  short_median[0].median_cm.pop_back();
  EXPECT_THROW(sensitivity_figure(short_median), InputError);
  auto nan = two_sources();
  nan[1].q75_cm[0] = NAN;
  try {
    sensitivity_figure(nan);
    ADD_FAILURE() << "drew a NaN";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pushes"), std::string::npos) << e.what();
  }
  auto empty = two_sources();
  empty[0] = {"servo", {}, {}, {}, {}};
  EXPECT_THROW(sensitivity_figure(empty), InputError);
}

}  // namespace
}  // namespace gaitcoach
