#include "controller/demonstration/demonstration_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

DemonstrationSet sample_set() {
  DemonstrationSet set;
  for (int i = 0; i < 6; ++i) {
    Demonstration d;
    d.t = i % 3;
    d.sensors = {0.1 * i - 0.33, -1.0 / (i + 3)};
    d.correction = {1.5 * i, -0.25, 1e-7 * i, 12.0 / 7};
    d.session = i / 4;
    d.run = i % 2;
    d.time_s = 0.02 * i;
    d.time_to_fall_s = i == 2 ? 0.375 : kNoFall;
    set.points.push_back(d);
  }
  return set;
}

TEST(Demonstrations, TheTeachersMedianCorrectionSpeedIsOverConsecutivePointsOfARunThatMoved) {
  DemonstrationSet set;
  auto point = [&](int run, double time_s, double left_x, double right_y) {
    Demonstration d;
    d.run = run;
    d.time_s = time_s;
    d.correction = {left_x, 0, 0, right_y};
    set.points.push_back(d);
  };
  // Run 0 moves left X by 1, 2, then 4 mm per 20 ms (50, 100, 200 mm/s) and right Y once by
  // 0.6 mm (30 mm/s); the step from run 0's last point to run 1's first is no motion of the
  // teacher.
  point(0, 0.00, 0, 0);
  point(0, 0.02, 1, 0);
  point(0, 0.04, 3, 0.6);
  point(0, 0.06, 7, 0.6);
  point(1, 0.00, -20, 5);
  point(1, 0.02, -20, 5);
  EXPECT_NEAR(median_correction_speed_mm_per_s(set), 75.0, 1e-9);  // of 30, 50, 100, 200
  set.points.pop_back();
  set.points.pop_back();
  point(1, 0.00, -20, 5);
  point(1, 0.04, -19.6, 5);                                        // 10 mm/s
  EXPECT_NEAR(median_correction_speed_mm_per_s(set), 50.0, 1e-9);  // of 10, 30, 50, 100, 200
  EXPECT_TRUE(std::isnan(median_correction_speed_mm_per_s(DemonstrationSet{})));
}

TEST(Demonstrations, CsvRoundTripIsExact) {
  const auto dir = testing::temp_dir("demo-csv");
  const DemonstrationSet set = sample_set();
  write_demonstrations_csv(dir / "d.csv", set);
  const DemonstrationSet back = read_demonstrations_csv(dir / "d.csv");
  ASSERT_EQ(back.size(), set.size());
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto& a = set.points[i];
    const auto& b = back.points[i];
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.sensors, b.sensors);
    EXPECT_EQ(a.correction.as_array(), b.correction.as_array());
    EXPECT_EQ(a.session, b.session);
    EXPECT_EQ(a.run, b.run);
    EXPECT_EQ(a.time_s, b.time_s);
    EXPECT_EQ(a.time_to_fall_s, b.time_to_fall_s);
  }
}

TEST(Demonstrations, BadCellsAreNamedByFileLineAndColumn) {
  const auto dir = testing::temp_dir("demo-bad");
  const std::string header =
      "t,acc_x_mps2,acc_y_mps2,left_x_mm,left_y_mm,right_x_mm,right_y_mm,session,run,time_s,"
      "time_to_fall_s\n";
  const std::string good = "1,0.1,0.2,1,2,3,4,0,0,0.5,inf\n";
  const auto write = [&](const std::string& body) {
    std::ofstream(dir / "d.csv") << header << good << body;
    return testing::input_error_of([&] { read_demonstrations_csv(dir / "d.csv", 10); });
  };
  const auto expect_mentions = [&](const std::string& message, const std::string& column) {
    EXPECT_NE(message.find("d.csv:3"), std::string::npos) << message;
    EXPECT_NE(message.find(column), std::string::npos) << message;
  };
  expect_mentions(write("1.5,0.1,0.2,1,2,3,4,0,0,0.5,inf\n"), "'t'");
  expect_mentions(write("12,0.1,0.2,1,2,3,4,0,0,0.5,inf\n"), "'t'");  // beyond T = 10
  expect_mentions(write("1,nan,0.2,1,2,3,4,0,0,0.5,inf\n"), "acc_x_mps2");
  expect_mentions(write("1,0.1,0.2,1,x,3,4,0,0,0.5,inf\n"), "left_y_mm");
  expect_mentions(write("1,0.1,0.2,1,2,3,4,-1,0,0.5,inf\n"), "session");
  expect_mentions(write("1,0.1,0.2,1,2,3,4,0,0,-0.5,inf\n"), "time_s");
  expect_mentions(write("1,0.1,0.2,1,2,3,4,0,0,0.5,-2\n"), "time_to_fall_s");
  expect_mentions(write("1,0.1,0.2,1,2,3\n"), "d.csv:3");
  std::ofstream(dir / "d.csv") << "t,acc_x_mps2\n1,2\n";
  EXPECT_NE(testing::input_error_of([&] {
              read_demonstrations_csv(dir / "d.csv");
            }).find("missing column"),
            std::string::npos);
  EXPECT_NE(
      testing::input_error_of([&] { read_demonstrations_csv(dir / "none.csv"); }).find("none.csv"),
      std::string::npos);
}

TEST(Demonstrations, JointDemonstrationCsvRoundTripIsExactAndBadCellsAreNamed) {
  const auto dir = testing::temp_dir("joint-demo-csv");
  HipDemonstration a;
  a.t = 3;
  a.sensors = {0.5, -0.25};
  a.correction = {0.01, -0.02, 0.03, 1e-9};
  a.session = 1;
  a.run = 4;
  a.time_s = 2.5;
  a.time_to_fall_s = 0.75;
  HipDemonstration b;
  b.sensors = {-9.5, 19.0};
  std::vector<HipDemonstration> points{a, b};
  write_joint_demonstrations_csv(dir / "j.csv", points);
  const auto back = read_joint_demonstrations_csv(dir / "j.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].t, 3);
  EXPECT_EQ(back[0].correction.as_array(), a.correction.as_array());
  EXPECT_EQ(back[0].session, 1);
  EXPECT_EQ(back[0].run, 4);
  EXPECT_EQ(back[0].time_s, 2.5);
  EXPECT_EQ(back[0].time_to_fall_s, 0.75);
  EXPECT_EQ(back[1].sensors[1], 19.0);
  EXPECT_EQ(back[1].time_to_fall_s, kNoFall);
  const auto t_error =
      testing::input_error_of([&] { read_joint_demonstrations_csv(dir / "j.csv", 2); });
  EXPECT_NE(t_error.find("j.csv:2: column 't'"), std::string::npos) << t_error;  // t = 3 >= T

  std::ofstream(dir / "bad.csv")
      << "t,acc_x_mps2,acc_y_mps2,left_hip_roll_rad,left_hip_pitch_rad,right_hip_roll_rad,"
         "right_hip_pitch_rad,session,run,time_s,time_to_fall_s\n"
      << "1,0.1,0.2,0,0,0,0,0,0,0,inf\n"
      << "1,0.1,0.2,0,nan,0,0,0,0,0.02,inf\n";
  const auto cell_error =
      testing::input_error_of([&] { read_joint_demonstrations_csv(dir / "bad.csv"); });
  EXPECT_NE(cell_error.find("bad.csv:3: column 'left_hip_pitch_rad'"), std::string::npos)
      << cell_error;
}

TEST(Demonstrations, AJointDemoDirectoryRoundTripsAndAnUnknownInterfaceIsRefused) {
  const auto dir = testing::temp_dir("joint-demo-dir");
  DemoDirectory demo;
  demo.interface = DemoInterface::kJoints;
  demo.cycle_dir = "../cycle";
  for (int run = 0; run < 3; ++run) {
    HipDemonstration d;
    d.run = run;
    d.t = run;
    d.correction.left_pitch_rad = 0.01 * run;
    if (run == 2) d.time_to_fall_s = 0.5;
    demo.joint_demonstrations.push_back(d);
  }
  save_demo_directory(dir / "demo", demo);
  EXPECT_TRUE(std::filesystem::exists(dir / "demo" / "joint_demonstrations.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "demo" / "demonstrations.csv"));
  const DemoDirectory back = load_demo_directory(dir / "demo");
  EXPECT_EQ(back.interface, DemoInterface::kJoints);
  ASSERT_EQ(back.joint_demonstrations.size(), 3u);
  EXPECT_EQ(back.joint_demonstrations[2].correction.left_pitch_rad, 0.02);
  EXPECT_EQ(back.info["runs"], 3);
  EXPECT_EQ(back.info["falls"], 1);

  nlohmann::json info = back.info;
  info["interface"] = "hands";
  std::ofstream(dir / "demo" / "demo.json") << info.dump();
  const auto e = testing::input_error_of([&] { load_demo_directory(dir / "demo"); });
  EXPECT_NE(e.find("\"interface\" is \"hands\""), std::string::npos) << e;
  // A directory from before interfaces were recorded is of the feet.
  DemoDirectory old;
  old.cycle_dir = "../cycle";
  old.demonstrations.points.resize(2);
  save_demo_directory(dir / "old", old);
  nlohmann::json old_info = nlohmann::json::parse(std::ifstream(dir / "old" / "demo.json"));
  old_info.erase("interface");
  std::ofstream(dir / "old" / "demo.json") << old_info.dump();
  EXPECT_EQ(load_demo_directory(dir / "old").interface, DemoInterface::kFeet);
}

TEST(Demonstrations, MarkFallGivesEachPointOfTheRunItsTimeToTheFall) {
  DemonstrationSet set = sample_set();
  mark_fall(set, 0, 1, 1.0);
  for (const auto& d : set.points) {
    if (d.session == 0 && d.run == 1) {
      EXPECT_DOUBLE_EQ(d.time_to_fall_s, 1.0 - d.time_s);
    } else if (d.time_s != 0.04) {
      EXPECT_EQ(d.time_to_fall_s, kNoFall);
    }
  }
}

TEST(Demonstrations, DemoDirectoryRoundTripAndTruncation) {
  const auto base = testing::temp_dir("demo-dir");
  DemoDirectory demo;
  demo.demonstrations = sample_set();
  demo.cycle_dir = "../cycle";
  demo.info = {{"teacher", "bot"}};
  save_demo_directory(base / "demos", demo);
  const DemoDirectory back = load_demo_directory(base / "demos");
  EXPECT_EQ(back.demonstrations.size(), 6u);
  EXPECT_EQ(back.info["points"], 6);
  EXPECT_EQ(back.info["sessions"], 2);
  EXPECT_EQ(back.info["runs"], 4);
  EXPECT_EQ(back.info["falls"], 1);
  EXPECT_EQ(back.info["teacher"], "bot");
  EXPECT_EQ(resolved_cycle_dir(base / "demos", back), base / "demos" / "../cycle");
  std::string csv = testing::read_file(base / "demos" / "demonstrations.csv");
  csv.resize(csv.rfind('\n', csv.size() - 2) + 1);  // the last row lost
  std::ofstream(base / "demos" / "demonstrations.csv") << csv;
  EXPECT_NE(testing::input_error_of([&] { load_demo_directory(base / "demos"); }).find("demo.json"),
            std::string::npos);
  EXPECT_THROW(load_demo_directory(base / "nothing"), InputError);
}

// mu = 0, sigma = 1 for AccX and AccY: the deviation of a point is |S|.
SensorModel unit_model(int T) {
  SensorModel m;
  m.mean.assign(static_cast<std::size_t>(T), {});
  m.sigma.assign(static_cast<std::size_t>(T), {});
  for (auto& s : m.sigma) s.fill(1.0);
  return m;
}

TEST(Demonstrations, PointSelectionKeepsCorrectionsFollowedByRecovery) {
  const int T = 10;
  const double dt = 0.02;  // horizon 0.5 cycle = 5 timesteps = 0.1 s
  SelectionOptions options;
  options.rule = SelectionRule::kPoints;  // the point rules, an option since issue 19
  options.horizon_cycles = 0.5;
  options.min_recovery = 0.25;
  options.min_deviation_sigma = 1.0;
  options.no_fall_s = 0.31;
  DemonstrationSet rec;
  const auto add = [&](int session, int run, int k, double dev, double correction_mm) {
    Demonstration d;
    d.session = session;
    d.run = run;
    d.t = k % T;
    d.time_s = dt * k;
    d.sensors = {0.6 * dev, 0.8 * dev};  // |S| = dev
    d.correction.left_y_mm = correction_mm;
    rec.points.push_back(d);
  };
  // Run 0: corrected while the deviation falls from 4 sigma to 1 in 13 steps (a recovery: five
  // steps on it is 1.25 sigma less, more than a quarter), then 20 uncorrected steps near mu.
  for (int k = 0; k <= 12; ++k) add(0, 0, k, 4.0 - 0.25 * k, 5.0);
  for (int k = 13; k < 33; ++k) add(0, 0, k, 0.5, 0.0);
  // Run 1: corrected while the deviation grows from 2 to 6, and the run falls at step 40.
  for (int k = 0; k < 40; ++k) add(0, 1, k, 2.0 + 0.1 * k, -3.0);
  mark_fall(rec, 0, 1, dt * 40);
  // Session 1: a correction given near mu, then three the session stops too soon to judge.
  add(1, 0, 0, 0.5, 1.0);
  for (int k = 1; k <= 3; ++k) add(1, 0, k, 3.0, 1.0);

  const Selection s = select_good_examples(rec, unit_model(T), dt, options);
  const SelectionReport& r = s.report;
  EXPECT_EQ(r.total, 77u);
  EXPECT_EQ(r.zero_correction, 20u);
  EXPECT_EQ(r.kept, 13u);
  EXPECT_EQ(r.before_fall, 15u);  // the last 0.31 s of run 1
  EXPECT_EQ(r.no_recovery, 25u);  // the rest of run 1
  EXPECT_EQ(r.near_mean, 1u);
  EXPECT_EQ(r.unjudged, 3u);
  for (const auto& d : s.kept.points) {
    EXPECT_EQ(d.run, 0);
    EXPECT_EQ(d.correction.left_y_mm, 5.0);
  }
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["kept"], r.kept);
  EXPECT_EQ(j["total"], 77);
}

TEST(Demonstrations, SelectionRefusesPointsOutsideTheModel) {
  DemonstrationSet rec;
  rec.points.resize(1);
  rec.points[0].t = 12;
  EXPECT_THROW(select_good_examples(rec, unit_model(10), 0.02), InputError);
  SelectionOptions bad;
  bad.min_recovery = 1.5;
  rec.points[0].t = 1;
  EXPECT_THROW(select_good_examples(rec, unit_model(10), 0.02, bad), InputError);
}

}  // namespace
}  // namespace gaitcoach
