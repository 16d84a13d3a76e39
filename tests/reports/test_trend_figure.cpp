#include "reports/trend_figure.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

std::vector<TrendPoint> nights() {
  std::vector<TrendPoint> p;
  const double medians[] = {520.0, 540.0, 610.0, 300.0, 580.0};
  const double rates[] = {0.1, 0.2, 0.3, 0.0, 0.2};
  for (int i = 0; i < 5; ++i) {
    TrendPoint t;
    t.run_id = 10 + 3 * i;
    t.run_time = "2024-05-0" + std::to_string(i + 1) + "T02:00:00Z";
    t.git_commit = "abc" + std::to_string(i);
    t.trials = 30;
    t.median_cm = medians[i];
    t.finish_rate = rates[i];
    p.push_back(t);
  }
  return p;
}

TEST(TrendFigure, CsvHoldsEveryRunInOrderWithItsMarks) {
  const FigureData data =
      trend_figure(nights(), {{16, "marked baseline"}, {19, "compared with"}, {16, "again"}});
  const auto rows = testing::lines(data.csv);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], "run,run_id,run_time,git_commit,trials,median_cm,finish_rate,marks");
  EXPECT_EQ(rows[1], "1,10,2024-05-01T02:00:00Z,abc0,30,520,0.1,");
  EXPECT_EQ(rows[3], "3,16,2024-05-03T02:00:00Z,abc2,30,610,0.3,marked baseline; again");
  EXPECT_EQ(rows[4], "4,19,2024-05-04T02:00:00Z,abc3,30,300,0,compared with");
}

TEST(TrendFigure, MarkedRunIsDrawnWhereItsRunIs) {
  FigureData data = trend_figure(nights(), {{16, "baseline"}});
  const cv::Mat image = data.figure->render();
  for (int panel = 0; panel < 2; ++panel) {
    const plot::PixelMap& m = data.figure->axes(panel).map();
    // The third run (index 3) carries the mark: its vertical line crosses the panel there.
    const int col = static_cast<int>(std::lround(m.col(3.0)));
    const cv::Rect area = m.plot_area();
    int marked = 0;
    for (int row = area.y + 2; row < area.y + area.height - 2; row += 4) {
      const cv::Vec3b p = image.at<cv::Vec3b>(row, col);
      if (p[2] > 150 && p[0] < 120 && p[1] < 120) ++marked;  // the mark's red
    }
    EXPECT_GT(marked, area.height / 4 / 2) << "panel " << panel;
    // The finish-rate panel spans 0..100 %; the distance panel starts at 0.
    EXPECT_DOUBLE_EQ(m.y_range().lo, 0.0);
    if (panel == 1) {
      EXPECT_DOUBLE_EQ(m.y_range().hi, 100.0);
    }
  }
}

TEST(TrendFigure, OneRunAndFilesOnDisk) {
  const fs::path dir = testing::temp_dir("trend-figure");
  std::vector<TrendPoint> one{nights().front()};
  TrendFigureOptions options;
  options.course_cm = 1130.0;
  const FigureFiles files =
      write_trend_figure(one, {{10, "baseline"}}, dir / "trend_zmp.png", options);
  EXPECT_EQ(files.csv, dir / "trend_zmp.csv");
  const cv::Mat read = cv::imread(files.png.string());
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, 1000);
  EXPECT_EQ(read.rows, 700);
  EXPECT_EQ(testing::lines(testing::read_file(files.csv)).size(), 2u);
}

TEST(TrendFigure, BadInputNamesTheProblem) {
  EXPECT_THROW(trend_figure({}, {}), InputError);
  try {
    trend_figure(nights(), {{11, "baseline"}});
    FAIL() << "a mark on a run that is not plotted was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run 11"), std::string::npos) << e.what();
  }
  auto bad = nights();
  bad[2].finish_rate = 1.5;
  EXPECT_THROW(trend_figure(bad, {}), InputError);
  bad = nights();
  bad[1].median_cm = std::nan("");
  EXPECT_THROW(trend_figure(bad, {}), InputError);
}

}  // namespace
}  // namespace gaitcoach
