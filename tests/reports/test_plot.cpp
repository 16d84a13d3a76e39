#include "reports/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach::reports::plot {
namespace {

cv::Vec3b at(const cv::Mat& img, double row, double col) {
  return img.at<cv::Vec3b>(cvRound(row), cvRound(col));
}

bool color_near(const cv::Vec3b& p, const Color& c, int tolerance) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(p[k] - static_cast<int>(c[k])) > tolerance) return false;
  }
  return true;
}

Color blend(const Color& c, double opacity, const Color& under) {
  Color out;
  for (int k = 0; k < 3; ++k) out[k] = std::round(opacity * c[k] + (1.0 - opacity) * under[k]);
  return out;
}

::testing::AssertionResult is_color(const cv::Mat& img, double row, double col, const Color& c,
                                    int tolerance) {
  const cv::Vec3b p = at(img, row, col);
  if (color_near(p, c, tolerance)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "pixel (row " << cvRound(row) << ", col " << cvRound(col) << ") is BGR(" << int(p[0])
         << "," << int(p[1]) << "," << int(p[2]) << "), expected BGR(" << c[0] << "," << c[1] << ","
         << c[2] << ") within " << tolerance;
}

const Color kWhite(255, 255, 255);

// The textbook quartiles of 1..9 (type 7): q1 = 3, median = 5, q3 = 7.
std::vector<double> one_to_nine() {
  return {4, 1, 9, 2, 8, 3, 7, 6, 5};
}

TEST(NiceTicks, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0, 1130}, {-0.037, 0.052}, {3, 4}, {-1e6, 7e6}, {0.001, 0.0013}, {-5, -4.2}}) {
    for (int max_ticks : {3, 5, 7, 10}) {
      const double step = nice_step(lo, hi, max_ticks);
      const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
      EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                  std::abs(mantissa - 5) < 1e-9)
          << lo << ".." << hi << " step " << step;
      const auto ticks = nice_ticks(lo, hi, max_ticks);
      EXPECT_LE(static_cast<int>(ticks.size()), max_ticks);
      EXPECT_GE(ticks.size(), 1u);
      for (double t : ticks) {
        EXPECT_GE(t, lo - 1e-9 * std::abs(hi - lo));
        EXPECT_LE(t, hi + 1e-9 * std::abs(hi - lo));
      }
    }
  }
  EXPECT_EQ(nice_ticks(0, 1130, 7), (std::vector<double>{0, 200, 400, 600, 800, 1000}));
  const TickRange r = nice_range(97.3, 1130, 7);
  EXPECT_DOUBLE_EQ(r.range.lo, 0.0);
  EXPECT_DOUBLE_EQ(r.range.hi, 1200.0);
  EXPECT_DOUBLE_EQ(r.step, 200.0);
}

TEST(NiceTicks, LabelsHaveTheDecimalsTheStepNeeds) {
  EXPECT_EQ(format_tick(0.1 + 0.2, 0.1), "0.3");
  EXPECT_EQ(format_tick(-1e-17, 0.5), "0.0");
  EXPECT_EQ(format_tick(1200, 200), "1200");
  EXPECT_EQ(format_tick(-0.04, 0.02), "-0.04");
}

TEST(PolicyColor, FixedPerPolicyAndDeterministicForOtherNames) {
  const std::vector<std::string> policies{"open-loop", "advised", "closed-loop", "sensor-joint",
                                          "hand-tuned"};
  for (std::size_t i = 0; i < policies.size(); ++i) {
    EXPECT_TRUE(has_policy_color(policies[i]));
    for (std::size_t j = i + 1; j < policies.size(); ++j) {
      EXPECT_FALSE(color_near(cv::Vec3b(policy_color(policies[i])[0], policy_color(policies[i])[1],
                                        policy_color(policies[i])[2]),
                              policy_color(policies[j]), 20))
          << policies[i] << " vs " << policies[j];
    }
  }
  EXPECT_FALSE(has_policy_color("my-experiment"));
  EXPECT_EQ(policy_color("my-experiment"), policy_color("my-experiment"));
  bool in_palette = false;
  for (std::size_t i = 0; i < palette_size(); ++i) {
    in_palette = in_palette || palette_color(i) == policy_color("my-experiment");
  }
  EXPECT_TRUE(in_palette);

  // The same policy gets the same colour in two unrelated figures; two non-policy names sharing
  // a hashed colour are still told apart within one Axes.
  Figure a("a"), b("b");
  a.axes().line("closed-loop", {0, 1}, {0, 1});
  b.axes().line("open-loop", {0, 1}, {0, 1});
  b.axes().line("closed-loop", {0, 1}, {1, 0});
  EXPECT_EQ(a.axes().color_of("closed-loop"), policy_color("closed-loop"));
  EXPECT_EQ(b.axes().color_of("closed-loop"), policy_color("closed-loop"));
  Figure c("c");
  LineStyle taken;
  taken.color = policy_color("actual");
  c.axes().line("command", {0, 1}, {0, 1}, taken);
  c.axes().line("actual", {0, 1}, {0, 1});
  EXPECT_NE(c.axes().color_of("actual"), policy_color("actual"));
}

TEST(BoxPlot, MedianBoxAndWhiskersLandOnTheAxesMapping) {
  Figure fig("box", 600, 400);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  const BoxStats st = box_stats(one_to_nine());
  ASSERT_DOUBLE_EQ(st.q1, 3);
  ASSERT_DOUBLE_EQ(st.median, 5);
  ASSERT_DOUBLE_EQ(st.q3, 7);
  ASSERT_DOUBLE_EQ(st.whisker_low, 1);
  ASSERT_DOUBLE_EQ(st.whisker_high, 9);
  ax.boxes({{"open-loop", {"9/9 finished"}, st, std::nullopt}});
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const BoxStyle& bs = ax.box_style();
  const Color c = policy_color("open-loop");
  const double cx = m.col(0);
  const double half = std::min(bs.width * m.plot_area().width, double(bs.max_width_px)) / 2.0;

  // The median line spans the box at the row the mapping gives for the median.
  const double median_row = m.row(5);
  for (double dx = -0.8 * half; dx <= 0.8 * half; dx += 1.0) {
    ASSERT_TRUE(is_color(img, median_row, cx + dx, bs.median_color, 40));
  }
  // The box spans q1..q3: filled inside, outlined at q3 and q1, background beyond.
  const double inside = cx + 0.5 * half;
  EXPECT_TRUE(is_color(img, m.row(7), inside, c, 60));
  EXPECT_TRUE(is_color(img, m.row(3), inside, c, 60));
  const Color fill = blend(c, bs.fill_opacity, kWhite);
  // (Outline and median are 2-3 px lines with an anti-aliased fringe.)
  for (double r = m.row(7) + 4; r <= m.row(3) - 4; r += 1.0) {
    if (std::abs(r - median_row) <= 4) continue;
    ASSERT_TRUE(is_color(img, r, inside, fill, 4))
        << "median row " << median_row << " q3 row " << m.row(7) << " q1 row " << m.row(3);
  }
  EXPECT_TRUE(is_color(img, m.row(7) - 4, inside + 0.3 * half, kWhite, 0));
  EXPECT_TRUE(is_color(img, m.row(3) + 4, inside + 0.3 * half, kWhite, 0));
  // Whiskers: a line from the box to a cap at the minimum and at the maximum.
  EXPECT_TRUE(is_color(img, m.row(8), cx, c, 40));
  EXPECT_TRUE(is_color(img, m.row(2), cx, c, 40));
  EXPECT_TRUE(is_color(img, m.row(9), cx + 0.2 * half, c, 40));
  EXPECT_TRUE(is_color(img, m.row(1), cx - 0.2 * half, c, 40));
  EXPECT_TRUE(is_color(img, m.row(9) - 4, cx, kWhite, 0));
  EXPECT_TRUE(is_color(img, m.row(1) + 4, cx, kWhite, 0));
}

TEST(BoxPlot, HorizontalBoxesPutValuesAlongXAndCategoriesDownY) {
  Figure fig("box", 700, 400);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  BoxStyle style;
  style.orientation = Orientation::kHorizontal;
  ax.boxes({{"open-loop", {}, box_stats(one_to_nine()), std::nullopt},
            {"closed-loop", {}, box_stats({10, 12, 14, 16, 18}), std::nullopt}},
           style);
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  // The first category is on top.
  const double first = m.row(1), second = m.row(0);
  EXPECT_LT(first, second);
  for (double dy = -10; dy <= 10; dy += 1) {
    ASSERT_TRUE(is_color(img, first + dy, m.col(5), style.median_color, 40));
    ASSERT_TRUE(is_color(img, second + dy, m.col(14), style.median_color, 40));
  }
  EXPECT_TRUE(is_color(img, first, m.col(9) + 4, kWhite, 0));
}

TEST(BoxPlot, TukeyOutliersArePlusSigns) {
  std::vector<double> v = one_to_nine();
  v.push_back(40);
  const BoxStats st = box_stats(v, Whiskers::kTukey);
  ASSERT_EQ(st.outliers, std::vector<double>{40});
  EXPECT_DOUBLE_EQ(st.whisker_high, 9);
  EXPECT_DOUBLE_EQ(st.whisker_low, 1);
  Figure fig("box", 600, 400);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  ax.boxes({{"advised", {}, st, std::nullopt}});
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const Color c = policy_color("advised");
  const int s = ax.box_style().outlier_size_px;
  const double r = m.row(40), x = m.col(0);
  EXPECT_TRUE(is_color(img, r, x, c, 40));
  EXPECT_TRUE(is_color(img, r, x + s - 1, c, 60));
  EXPECT_TRUE(is_color(img, r, x - s + 1, c, 60));
  EXPECT_TRUE(is_color(img, r - s + 1, x, c, 60));
  EXPECT_TRUE(is_color(img, r + s - 1, x, c, 60));
  EXPECT_TRUE(is_color(img, r - s + 1, x + s - 1, kWhite, 0));
  EXPECT_TRUE(is_color(img, r + s - 1, x - s + 1, kWhite, 0));
}

TEST(Series, LinePassesThroughItsMappedPixels) {
  Figure fig("line", 800, 500);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  const std::vector<double> x{0, 1, 2, 3, 4}, y{0, 3, 1, 4, 2};
  ax.line("actual", x, y);
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const Color c = ax.color_of("actual");
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    for (double f : {0.0, 0.25, 0.5, 0.75}) {
      const double xi = x[i] + f, yi = y[i] + f * (y[i + 1] - y[i]);
      ASSERT_TRUE(is_color(img, m.row(yi), m.col(xi), c, 70)) << "at x=" << xi;
    }
  }
  // Far from the polyline: background.
  EXPECT_TRUE(is_color(img, m.row(3.5), m.col(0.5), kWhite, 0));
  EXPECT_TRUE(is_color(img, m.row(0.2), m.col(2.5), kWhite, 0));
}

TEST(Series, BandFillsBetweenItsBoundsOnly) {
  Figure fig("band", 800, 500);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  BandStyle style;
  style.opacity = 0.25;
  ax.band("3 sigma", {0, 5, 10}, {2, 1, 2}, {6, 7, 6}, style);
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const Color fill = blend(ax.color_of("3 sigma"), 0.25, kWhite);
  for (double x : {1.0, 5.0, 9.0}) {
    const double lower = x <= 5 ? 2 - x / 5 : 1 + (x - 5) / 5;
    const double upper = x <= 5 ? 6 + x / 5 : 7 - (x - 5) / 5;
    for (double r = m.row(upper) + 2; r <= m.row(lower) - 2; r += 1.0) {
      ASSERT_TRUE(is_color(img, r, m.col(x), fill, 3)) << "x=" << x;
    }
    EXPECT_TRUE(is_color(img, m.row(upper) - 3, m.col(x), kWhite, 0));
    EXPECT_TRUE(is_color(img, m.row(lower) + 3, m.col(x), kWhite, 0));
  }
}

TEST(Series, ErrorBarsCapAtTheirBounds) {
  Figure fig("error", 600, 400);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  ax.error_bars("mean", {1, 2}, {5, 6}, {3, 5}, {8, 7});
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const Color c = ax.color_of("mean");
  EXPECT_TRUE(is_color(img, m.row(8), m.col(1) + 4, c, 40));
  EXPECT_TRUE(is_color(img, m.row(3), m.col(1) - 4, c, 40));
  EXPECT_TRUE(is_color(img, m.row(6.5), m.col(1), c, 40));
  EXPECT_TRUE(is_color(img, m.row(8) - 4, m.col(1), kWhite, 0));
}

TEST(Series, RuleIsDashedAcrossThePlot) {
  Figure fig("rule", 600, 400);
  Axes& ax = fig.axes();
  ax.set_grid(false);
  ax.line("x", {0, 10}, {0, 1});
  RuleStyle style;
  ax.hline(0.8, "course end", style);
  const cv::Mat img = fig.render();
  const PixelMap& m = ax.map();
  const cv::Rect area = m.plot_area();
  int on = 0, off = 0;
  for (int c = area.x + 2; c < area.x + area.width / 2; ++c) {
    (color_near(at(img, m.row(0.8), c), style.color, 40) ? on : off)++;
  }
  EXPECT_GT(on, off);  // mostly dashes
  EXPECT_GT(off, 10);  // with gaps
  bool labelled = false;
  for (const auto& t : ax.texts()) labelled = labelled || t.text == "course end";
  EXPECT_TRUE(labelled);
}

TEST(Legend, DrawnForTwoSeriesNotForOne) {
  Figure one("one series", 800, 500);
  one.axes().line("closed-loop", {0, 1, 2}, {1, 2, 1});
  const cv::Mat img1 = one.render();
  EXPECT_FALSE(one.axes().legend_rect().has_value());
  // Nothing but background between the title and the plot.
  const cv::Rect area1 = one.axes().map().plot_area();
  for (int r = area1.y - 12; r < area1.y - 1; ++r) {
    for (int c = area1.x + area1.width / 2; c < area1.x + area1.width; ++c) {
      ASSERT_TRUE(is_color(img1, r, c, kWhite, 0));
    }
  }

  Figure two("two series", 800, 500);
  two.axes().line("closed-loop", {0, 1, 2}, {1, 2, 1});
  two.axes().line("open-loop", {0, 1, 2}, {2, 1, 2});
  const cv::Mat img2 = two.render();
  ASSERT_TRUE(two.axes().legend_rect().has_value());
  const cv::Rect legend = *two.axes().legend_rect();
  EXPECT_EQ(legend & cv::Rect(0, 0, img2.cols, img2.rows), legend);
  EXPECT_TRUE((legend & two.axes().map().plot_area()).empty()) << "the legend hides data";
  int closed = 0, open = 0;
  for (int r = legend.y; r < legend.y + legend.height; ++r) {
    for (int c = legend.x; c < legend.x + legend.width; ++c) {
      closed += color_near(img2.at<cv::Vec3b>(r, c), policy_color("closed-loop"), 10);
      open += color_near(img2.at<cv::Vec3b>(r, c), policy_color("open-loop"), 10);
    }
  }
  EXPECT_GT(closed, 20);
  EXPECT_GT(open, 20);
  int names = 0;
  for (const auto& t : two.axes().texts())
    names += t.text == "closed-loop" || t.text == "open-loop";
  EXPECT_EQ(names, 2);
}

// Every piece of text inside the image, and the image's border untouched.
void expect_nothing_clipped(Figure& fig, const cv::Mat& img) {
  const cv::Rect image(0, 0, img.cols, img.rows);
  for (const auto& t : fig.texts()) {
    EXPECT_EQ(t.rect_px & image, t.rect_px) << "'" << t.text << "' leaves the image";
  }
  for (int c = 0; c < img.cols; ++c) {
    ASSERT_TRUE(is_color(img, 0, c, kWhite, 0));
    ASSERT_TRUE(is_color(img, img.rows - 1, c, kWhite, 0));
  }
  for (int r = 0; r < img.rows; ++r) {
    ASSERT_TRUE(is_color(img, r, 0, kWhite, 0));
    ASSERT_TRUE(is_color(img, r, img.cols - 1, kWhite, 0));
  }
}

TEST(Layout, MarginsGrowWithLongTickLabelsAndNothingIsClipped) {
  Figure short_labels("short", 800, 500);
  short_labels.axes().set_y_label("distance (cm)");
  short_labels.axes().set_x_label("time (s)");
  short_labels.axes().line("a", {0, 1}, {0, 1});
  const cv::Mat img_short = short_labels.render();

  Figure long_labels("long", 800, 500);
  long_labels.axes().set_y_label("distance (cm)");
  long_labels.axes().set_x_label("time (s)");
  long_labels.axes().line("a", {0, 123456789}, {-123456789, 987654321});
  const cv::Mat img_long = long_labels.render();

  const int left_short = short_labels.axes().map().plot_area().x;
  const int left_long = long_labels.axes().map().plot_area().x;
  EXPECT_GT(left_long, left_short + 30);
  expect_nothing_clipped(short_labels, img_short);
  expect_nothing_clipped(long_labels, img_long);
  // Tick labels sit outside the plot area and do not overlap each other.
  const auto texts = long_labels.axes().texts();
  const cv::Rect area = long_labels.axes().map().plot_area();
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (texts[i].text == "a") continue;
    EXPECT_TRUE((texts[i].rect_px & area).empty()) << texts[i].text;
    for (std::size_t j = i + 1; j < texts.size(); ++j) {
      EXPECT_TRUE((texts[i].rect_px & texts[j].rect_px).empty())
          << "'" << texts[i].text << "' overlaps '" << texts[j].text << "'";
    }
  }
}

TEST(Layout, LongTitlesAndCategoryLabelsStayInside) {
  Figure fig(std::string(200, 'W'), 500, 300);
  fig.axes().set_title("a panel title far too long to fit in the width of this small panel");
  fig.axes().boxes(
      {{"sensor-joint with a long label", {"10/10 finished"}, box_stats({1, 2, 3}), std::nullopt},
       {"hand-tuned", {"0/10 finished"}, box_stats({2, 3, 4}), std::nullopt}});
  const cv::Mat img = fig.render();
  expect_nothing_clipped(fig, img);
}

TEST(Layout, TextIsAntiAliased) {
  Figure fig("aa", 600, 400);
  fig.axes().line("a", {0, 1}, {0, 1});
  const cv::Mat img = fig.render();
  int partial = 0;
  for (const auto& t : fig.axes().texts()) {
    const cv::Mat roi = img(t.rect_px);
    for (int r = 0; r < roi.rows; ++r) {
      for (int c = 0; c < roi.cols; ++c) {
        const int v = roi.at<cv::Vec3b>(r, c)[1];
        partial += v > 80 && v < 220;
      }
    }
  }
  EXPECT_GT(partial, 50);
}

TEST(BadInput, NonFiniteOrMismatchedSeriesNameTheFigureAndSeries) {
  Figure fig("Joint command vs actual");
  Axes& ax = fig.axes();
  ax.set_title("stable");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  for (const std::string& m : {message([&] {
                                 ax.line("command", {0, 1}, {0, nan});
                               }),
                               message([&] {
                                 ax.scatter("command", {0, inf}, {0, 1});
                               }),
                               message([&] {
                                 ax.band("command", {0, 1}, {0, 1}, {1});
                               }),
                               message([&] { ax.error_bars("command", {}, {}, {}, {}); })}) {
    EXPECT_NE(m.find("Joint command vs actual"), std::string::npos) << m;
    EXPECT_NE(m.find("stable"), std::string::npos) << m;
    EXPECT_NE(m.find("command"), std::string::npos) << m;
  }
  EXPECT_THROW(box_stats({}), InputError);
  EXPECT_THROW(box_stats({1, nan}), InputError);
  EXPECT_THROW(ax.boxes({}), InputError);
  EXPECT_THROW(ax.set_y_limits(1.0, 1.0), InputError);
  EXPECT_THROW(Figure("tiny", 100, 100), InputError);
  EXPECT_TRUE(ax.empty());  // nothing half-added
}

}  // namespace
}  // namespace gaitcoach::reports::plot
