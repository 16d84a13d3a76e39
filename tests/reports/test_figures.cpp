#include "reports/figures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "reports/png_write.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream l(line);
    while (std::getline(l, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    rows.push_back(fields);
  }
  return rows;
}

double number(const std::string& s) {
  return std::stod(s);
}

bool near(const cv::Vec3b& p, const plot::Color& c, int tolerance) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(p[k] - static_cast<int>(c[k])) > tolerance) return false;
  }
  return true;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

Evaluation evaluation(const std::string& policy, const std::vector<double>& distances,
                      double course_cm = 1130.0) {
  Evaluation e;
  e.policy = policy;
  e.engine = "zmp";
  e.course_cm = course_cm;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    TrialResult t;
    t.seed = 100 + i;
    t.distance_cm = distances[i];
    t.fell = distances[i] < course_cm;
    e.trials.push_back(t);
  }
  return e;
}

std::vector<Evaluation> three_policies() {
  return {evaluation("open-loop", {120, 80, 300, 210, 150, 95, 260, 180, 327, 140}),
          evaluation("hand-tuned", {400, 689, 350, 520, 610, 450, 300, 480, 560, 420}),
          evaluation("closed-loop", {1130, 956, 700, 1130, 820, 640, 1130, 900, 760, 880})};
}

TEST(DistanceFigure, CsvHoldsTheSummaryOfEveryEvaluation) {
  const auto evaluations = three_policies();
  const FigureData data = distance_figure(evaluations);
  const auto rows = parse_csv(data.csv);
  ASSERT_EQ(rows.size(), evaluations.size() + 1);
  EXPECT_EQ(rows[0],
            (std::vector<std::string>{"label", "policy", "engine", "trained_on", "course_cm",
                                      "trials", "finished", "whisker_low_cm", "q1_cm", "median_cm",
                                      "q3_cm", "whisker_high_cm", "outliers_cm"}));
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const auto& r = rows[i + 1];
    const DistanceSummary s = summarize(evaluations[i]);
    ASSERT_EQ(r.size(), 13u);
    EXPECT_EQ(r[1], evaluations[i].policy);
    EXPECT_EQ(number(r[4]), 1130.0);
    EXPECT_EQ(std::stoi(r[5]), s.trials);
    EXPECT_EQ(std::stoi(r[6]), s.finished);
    EXPECT_EQ(number(r[7]), s.min_cm);
    EXPECT_EQ(number(r[8]), s.q1_cm);
    EXPECT_EQ(number(r[9]), s.median_cm);
    EXPECT_EQ(number(r[10]), s.q3_cm);
    EXPECT_EQ(number(r[11]), s.max_cm);
    EXPECT_EQ(r[12], "");
  }
  EXPECT_EQ(std::stoi(rows[3][6]), 3);
}

TEST(DistanceFigure, DrawsBoxesAtTheirMediansTheCourseEndAndFinishCounts) {
  const auto evaluations = three_policies();
  FigureData data = distance_figure(evaluations);
  const cv::Mat img = data.figure->render();
  ASSERT_EQ(img.cols, 1000);
  ASSERT_EQ(img.rows, 600);
  const plot::Axes& ax = data.figure->axes();
  const plot::PixelMap& m = ax.map();
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const DistanceSummary s = summarize(evaluations[i]);
    const cv::Point median = m.pixel(static_cast<double>(i), s.median_cm);
    EXPECT_TRUE(near(img.at<cv::Vec3b>(median), ax.box_style().median_color, 40)) << i;
    const cv::Point q3 = m.pixel(static_cast<double>(i) + 0.2, s.q3_cm);
    EXPECT_TRUE(near(img.at<cv::Vec3b>(q3), plot::policy_color(evaluations[i].policy), 60)) << i;
    EXPECT_EQ(ax.color_of(evaluations[i].policy), plot::policy_color(evaluations[i].policy));
  }
  // The dashed course-end line at 1130 cm, between the boxes.
  int dashes = 0;
  for (double x = 0.3; x < 0.7; x += 0.01) {
    dashes += near(img.at<cv::Vec3b>(m.pixel(x, 1130.0)), plot::RuleStyle{}.color, 40);
  }
  EXPECT_GT(dashes, 15);
  EXPECT_LT(dashes, 40);
  std::vector<std::string> texts;
  for (const auto& t : data.figure->texts()) texts.push_back(t.text);
  for (const char* expected : {"Distance before falling", "distance before falling (cm)",
                               "course end", "open-loop", "0/10 finished", "3/10 finished"}) {
    EXPECT_NE(std::find(texts.begin(), texts.end(), expected), texts.end()) << expected;
  }
  EXPECT_GT(m.row(0.0), m.row(1130.0));
  EXPECT_DOUBLE_EQ(m.y_range().lo, 0.0);
  EXPECT_GE(m.y_range().hi, 1130.0);
}

TEST(DistanceFigure, RepeatedPoliciesAreToldApartByEngine) {
  auto evaluations = three_policies();
  evaluations.push_back(evaluations[0]);
  evaluations.back().engine = "sine";
  const auto rows = parse_csv(distance_figure(evaluations).csv);
  EXPECT_EQ(rows[1][0], "open-loop / zmp");
  EXPECT_EQ(rows[4][0], "open-loop / sine");
  EXPECT_EQ(rows[2][0], "hand-tuned");
}

TEST(DistanceFigure, WritesPngAndCsvAndNoTemporaryFiles) {
  const fs::path dir = testing::temp_dir("figures-distance");
  const auto evaluations = three_policies();
  const FigureFiles files = write_distance_figure(evaluations, dir / "distance.png");
  EXPECT_EQ(files.png, dir / "distance.png");
  EXPECT_EQ(files.csv, dir / "distance.csv");
  const cv::Mat png = cv::imread(files.png.string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.size(), cv::Size(1000, 600));
  EXPECT_EQ(testing::read_file(files.csv), distance_figure(evaluations).csv);
  auto names = files_in(dir);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"distance.csv", "distance.png"}));
  // Writing again replaces both.
  write_distance_figure({evaluations[0]}, dir / "distance.png");
  EXPECT_EQ(parse_csv(testing::read_file(files.csv)).size(), 2u);
  EXPECT_EQ(files_in(dir).size(), 2u);
}

TEST(DistanceFigure, BadInputNamesFigureAndSeriesAndWritesNothing) {
  const fs::path dir = testing::temp_dir("figures-distance-bad");
  const fs::path png = dir / "distance.png";
  auto no_trials = three_policies();
  no_trials[1].trials.clear();
  auto nan = three_policies();
  nan[2].trials[4].distance_cm = std::numeric_limits<double>::quiet_NaN();
  auto inf = three_policies();
  inf[0].trials[0].distance_cm = std::numeric_limits<double>::infinity();

  const std::string empty = testing::input_error_of([&] { write_distance_figure({}, png); });
  EXPECT_NE(empty.find("Distance before falling"), std::string::npos) << empty;
  EXPECT_NE(empty.find("no evaluations"), std::string::npos) << empty;
  const std::string none = testing::input_error_of([&] { write_distance_figure(no_trials, png); });
  EXPECT_NE(none.find("Distance before falling"), std::string::npos) << none;
  EXPECT_NE(none.find("hand-tuned"), std::string::npos) << none;
  EXPECT_NE(none.find("no trials"), std::string::npos) << none;
  const std::string not_a_number =
      testing::input_error_of([&] { write_distance_figure(nan, png); });
  EXPECT_NE(not_a_number.find("closed-loop"), std::string::npos) << not_a_number;
  EXPECT_NE(not_a_number.find("seed 104"), std::string::npos) << not_a_number;
  const std::string infinite = testing::input_error_of([&] { write_distance_figure(inf, png); });
  EXPECT_NE(infinite.find("open-loop"), std::string::npos) << infinite;
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(SensorModelFigure, CsvAndBandMatchMeanAndThreeSigma) {
  std::vector<double> t;
  SensorSeries acc_x{"AccX", "m/s^2", {}, {}}, angle{"AngleY", "rad", {}, {}};
  for (int i = 0; i < 40; ++i) {
    t.push_back(i);
    acc_x.mean.push_back(std::sin(i * 0.157));
    acc_x.sigma.push_back(0.1 + 0.002 * i);
    angle.mean.push_back(0.02 * std::cos(i * 0.157));
    angle.sigma.push_back(0.003);
  }
  FigureData data = sensor_model_figure(t, {acc_x, angle});
  const auto rows = parse_csv(data.csv);
  ASSERT_EQ(rows.size(), 1 + 2 * t.size());
  EXPECT_EQ(rows[0], (std::vector<std::string>{"sensor", "unit", "timestep", "mean", "sigma",
                                               "lower", "upper"}));
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto& r = rows[1 + i];
    EXPECT_EQ(r[0], "AccX");
    EXPECT_EQ(r[1], "m/s^2");
    EXPECT_EQ(number(r[2]), t[i]);
    EXPECT_EQ(number(r[3]), acc_x.mean[i]);
    EXPECT_EQ(number(r[4]), acc_x.sigma[i]);
    EXPECT_EQ(number(r[5]), acc_x.mean[i] - 3.0 * acc_x.sigma[i]);
    EXPECT_EQ(number(r[6]), acc_x.mean[i] + 3.0 * acc_x.sigma[i]);
    EXPECT_EQ(rows[1 + t.size() + i][0], "AngleY");
  }

  const cv::Mat img = data.figure->render();
  ASSERT_EQ(data.figure->axes_count(), 2);
  const plot::Axes& ax = data.figure->axes(0);
  const plot::PixelMap& m = ax.map();
  EXPECT_EQ(ax.title(), "AccX");
  EXPECT_TRUE(ax.legend_rect().has_value());
  // Every panel has its legend, so the panels of a row line up.
  ASSERT_TRUE(data.figure->axes(1).legend_rect().has_value());
  EXPECT_EQ(data.figure->axes(1).map().plot_area().y, m.plot_area().y);
  const int i = 25;
  const double upper = acc_x.mean[i] + 3 * acc_x.sigma[i];
  const double lower = acc_x.mean[i] - 3 * acc_x.sigma[i];
  const cv::Vec3b white(255, 255, 255);
  EXPECT_EQ(img.at<cv::Vec3b>(m.pixel(t[i], upper) + cv::Point(0, -4)), white);
  EXPECT_EQ(img.at<cv::Vec3b>(m.pixel(t[i], lower) + cv::Point(0, 4)), white);
  EXPECT_NE(img.at<cv::Vec3b>(m.pixel(t[i], (upper + acc_x.mean[i]) / 2)), white);
  EXPECT_NE(img.at<cv::Vec3b>(m.pixel(t[i], (lower + acc_x.mean[i]) / 2)), white);
  EXPECT_TRUE(near(img.at<cv::Vec3b>(m.pixel(t[i], acc_x.mean[i])), ax.color_of("mean"), 50));
  EXPECT_EQ(data.figure->axes(1).title(), "AngleY");
}

TEST(SensorModelFigure, BadInputNamesFigureAndSensorAndWritesNothing) {
  const fs::path dir = testing::temp_dir("figures-sensor-bad");
  const std::vector<double> t{0, 1, 2};
  const SensorSeries ok{"AccX", "m/s^2", {0, 1, 0}, {0.1, 0.1, 0.1}};
  SensorSeries nan_sigma{"AccY", "m/s^2", {0, 1, 0}, {0.1, NAN, 0.1}};
  SensorSeries short_mean{"AngleX", "rad", {0, 1}, {0.1, 0.1, 0.1}};
  SensorSeries negative{"AngleY", "rad", {0, 1, 0}, {0.1, -0.1, 0.1}};
  const fs::path png = dir / "sensors.png";
  for (const auto& [sensors, name] : std::vector<std::pair<std::vector<SensorSeries>, std::string>>{
           {{ok, nan_sigma}, "AccY"}, {{short_mean}, "AngleX"}, {{ok, negative}, "AngleY"}}) {
    const std::string m =
        testing::input_error_of([&] { write_sensor_model_figure(t, sensors, png); });
    EXPECT_NE(m.find("Sensor model over the walk cycle"), std::string::npos) << m;
    EXPECT_NE(m.find(name), std::string::npos) << m;
  }
  EXPECT_THROW(write_sensor_model_figure({}, {ok}, png), InputError);
  EXPECT_THROW(write_sensor_model_figure(t, {}, png), InputError);
  EXPECT_THROW(write_sensor_model_figure({0, INFINITY, 2}, {ok}, png), InputError);
  EXPECT_TRUE(files_in(dir).empty());
}

std::vector<TimeSeriesPanel> stable_and_falling() {
  TimeSeriesPanel stable{"stable", "acceleration (m/s^2)", {}, {{"AccX", {}}, {"AccY", {}}}};
  TimeSeriesPanel falling{"losing balance", "acceleration (m/s^2)", {}, {{"AccY", {}}}};
  for (int i = 0; i < 60; ++i) {
    const double t = i * 0.01;
    stable.time_s.push_back(t);
    stable.series[0].values.push_back(0.3 * std::sin(t * 12));
    stable.series[1].values.push_back(1.1 * std::cos(t * 12) + 0.1);
    falling.time_s.push_back(t + 2.0);
    falling.series[0].values.push_back(1.1 * std::cos(t * 12) * (1 + 4 * t));
  }
  return {stable, falling};
}

TEST(TimeSeriesFigure, CsvEqualsTheInputSeries) {
  const auto panels = stable_and_falling();
  const auto rows = parse_csv(time_series_figure(panels).csv);
  ASSERT_EQ(rows.size(), 1u + 60 * 3);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"panel", "series", "time_s", "value"}));
  std::size_t k = 1;
  for (const auto& p : panels) {
    for (const auto& s : p.series) {
      for (std::size_t i = 0; i < p.time_s.size(); ++i, ++k) {
        ASSERT_EQ(rows[k][0], p.title);
        ASSERT_EQ(rows[k][1], s.name);
        ASSERT_EQ(number(rows[k][2]), p.time_s[i]);
        ASSERT_EQ(number(rows[k][3]), s.values[i]);  // exact: shortest round-trip text
      }
    }
  }
}

TEST(TimeSeriesFigure, PanelsShareTheYRangeAndColoursByName) {
  const auto panels = stable_and_falling();
  FigureData data = time_series_figure(panels);
  const cv::Mat img = data.figure->render();
  ASSERT_EQ(data.figure->axes_count(), 2);
  double lo = 0, hi = 0;
  for (const auto& p : panels) {
    for (const auto& s : p.series) {
      lo = std::min(lo, *std::min_element(s.values.begin(), s.values.end()));
      hi = std::max(hi, *std::max_element(s.values.begin(), s.values.end()));
    }
  }
  const plot::Axes& stable = data.figure->axes(0);
  const plot::Axes& falling = data.figure->axes(1);
  EXPECT_EQ(stable.map().y_range().lo, falling.map().y_range().lo);
  EXPECT_EQ(stable.map().y_range().hi, falling.map().y_range().hi);
  EXPECT_LE(stable.map().y_range().lo, lo);
  EXPECT_GE(stable.map().y_range().hi, hi);
  EXPECT_EQ(stable.color_of("AccY"), falling.color_of("AccY"));
  EXPECT_NE(stable.color_of("AccX"), stable.color_of("AccY"));
  EXPECT_TRUE(stable.legend_rect().has_value());
  EXPECT_FALSE(falling.legend_rect().has_value());  // one series
  EXPECT_LT(stable.map().plot_area().y + stable.map().plot_area().height,
            falling.map().plot_area().y);
  EXPECT_EQ(img.rows, 660);
}

TEST(TimeSeriesFigure, BadInputNamesFigurePanelAndSeriesAndWritesNothing) {
  const fs::path dir = testing::temp_dir("figures-time-bad");
  const fs::path png = dir / "acc.png";
  TimeSeriesFigureOptions options;
  options.title = "Accelerometer";
  auto nan = stable_and_falling();
  nan[1].series[0].values[7] = std::numeric_limits<double>::quiet_NaN();
  const std::string m =
      testing::input_error_of([&] { write_time_series_figure(nan, png, options); });
  EXPECT_NE(m.find("Accelerometer"), std::string::npos) << m;
  EXPECT_NE(m.find("losing balance"), std::string::npos) << m;
  EXPECT_NE(m.find("AccY"), std::string::npos) << m;
  auto mismatch = stable_and_falling();
  mismatch[0].series[0].values.pop_back();
  EXPECT_NE(testing::input_error_of([&] {
              write_time_series_figure(mismatch, png, options);
            }).find("AccX"),
            std::string::npos);
  auto no_series = stable_and_falling();
  no_series[0].series.clear();
  EXPECT_THROW(write_time_series_figure(no_series, png, options), InputError);
  EXPECT_THROW(write_time_series_figure({}, png, options), InputError);
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(WriteFigure, RefusesANonPngNameAndAMissingDirectory) {
  const fs::path dir = testing::temp_dir("figures-write");
  FigureData data = time_series_figure(stable_and_falling());
  EXPECT_THROW(write_figure(data, dir / "acc.csv"), InputError);
  EXPECT_THROW(write_figure(data, dir / "missing" / "acc.png"), InputError);
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(AtomicWrite, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path dir = testing::temp_dir("atomic-write");
  write_file_atomic(dir / "a.txt", "first");
  write_file_atomic(dir / "a.txt", "second, longer");
  EXPECT_EQ(testing::read_file(dir / "a.txt"), "second, longer");
  write_png_atomic(dir / "b.png", cv::Mat(20, 30, CV_8UC3, cv::Scalar(10, 20, 30)));
  const cv::Mat back = cv::imread((dir / "b.png").string());
  ASSERT_EQ(back.size(), cv::Size(30, 20));
  EXPECT_EQ(back.at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(files_in(dir).size(), 2u);
  EXPECT_THROW(write_png_atomic(dir / "c.png", cv::Mat()), InputError);
  const std::string m =
      testing::input_error_of([&] { write_file_atomic(dir / "no" / "d.txt", "x"); });
  EXPECT_NE(m.find("d.txt"), std::string::npos) << m;
  EXPECT_EQ(files_in(dir).size(), 2u);
}

}  // namespace
}  // namespace gaitcoach
