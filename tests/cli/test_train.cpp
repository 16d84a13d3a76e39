#include <gtest/gtest.h>

#include <fstream>

#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// A cycle directory and a demonstration directory beside it: one run that recovers from
// 4 sigma under the teacher's corrections, one that gets worse and falls.
std::filesystem::path make_demos(const std::filesystem::path& base,
                                 const nlohmann::json& smoothing_window = 7,
                                 bool smoothed_model = true) {
  std::filesystem::create_directories(base);
  const int T = 10;
  CycleDirectory cycle;
  cycle.cycle = testing::synthetic_walk_cycle(T);
  cycle.sensors.mean.assign(T, {});
  cycle.sensors.sigma.assign(T, {});
  for (auto& s : cycle.sensors.sigma) s.fill(1.0);
  // The stable walk's readings smoothed as the demonstrations' were, for the anomaly gate and
  // the selection. The raw readings swing with the steps, which the smoothing averages out.
  if (smoothed_model) cycle.smoothed = SmoothedSensorModel{7, cycle.sensors};
  for (int t = 0; t < T; ++t) cycle.sensors.mean[t][kAccY] = t % 2 == 0 ? 3.0 : -3.0;
  save_cycle_directory(base / "cycle", cycle);

  DemoDirectory demo;
  demo.cycle_dir = "../cycle";
  demo.info["smoothing_window"] = smoothing_window;
  for (int run = 0; run < 2; ++run) {
    for (int k = 0; k < 40; ++k) {
      Demonstration d;
      d.t = k % T;
      d.run = run;
      d.time_s = 0.02 * k;
      const double dev = run == 0 ? std::max(0.5, 4.0 - 0.25 * k) : 2.0 + 0.1 * k;
      d.sensors = {0.6 * dev, 0.8 * dev};
      d.correction = {1.0 + k, -2.0, 0.5, run == 0 ? 3.0 : -3.0};
      demo.demonstrations.points.push_back(d);
    }
  }
  mark_fall(demo.demonstrations, 0, 1, 0.8);
  save_demo_directory(base / "demos", demo);
  return base / "demos";
}

TEST(CliTrain, SelectsFitsAndWritesAPolicyDirectory) {
  const auto base = testing::temp_dir("cli-train");
  const auto demos = make_demos(base);
  auto r = testing::run_gaitcoach("train --demos '" + demos.string() + "' --out '" +
                                  (base / "policy").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  // The same selection, computed here from the library, is what was trained on.
  const DemoDirectory demo = load_demo_directory(demos);
  const CycleDirectory cycle = load_cycle_directory(base / "cycle");
  const Selection s = select_good_examples(demo.demonstrations, cycle.smoothed->model, 0.02);
  ASSERT_GT(s.report.kept, 0u);
  ASSERT_LT(s.report.kept, s.report.total);
  // Judged against the raw readings' model, the points' deviations would be their steps'.
  ASSERT_NE(select_good_examples(demo.demonstrations, cycle.sensors, 0.02).report.kept,
            s.report.kept);
  EXPECT_NE(r.out.find("selected " + std::to_string(s.report.kept) + " of 80"), std::string::npos)
      << r.out;
  const LwrPolicy policy = load_policy_directory(base / "policy");
  EXPECT_EQ(policy.T(), 10);
  EXPECT_EQ(policy.demonstrations().size(), s.report.kept);
  for (const auto& d : policy.demonstrations()) EXPECT_EQ(d.correction.right_y_mm, 3.0);
  const nlohmann::json info = load_policy_info(base / "policy");
  EXPECT_EQ(info["selection_counts"]["kept"], s.report.kept);
  EXPECT_EQ(info["selection_counts"]["total"], 80);
  // Algorithm 1 smooths S over the window the demonstrations were recorded with.
  EXPECT_EQ(info["smoothing_window"], 7);
  const auto closed_loop = make_policy("closed-loop", cycle, base / "policy");
  EXPECT_EQ(closed_loop->describe()["smoothing_window"], 7);
  EXPECT_FALSE(closed_loop->describe().contains("max_correction_rate_mm_per_s"));
  // The same policy with its correction limited to the teacher's handles' fastest change.
  const auto limited = make_policy("closed-loop-limited", cycle, base / "policy");
  EXPECT_EQ(limited->name(), "closed-loop-limited");
  EXPECT_EQ(limited->describe()["smoothing_window"], 7);
  const double speed = median_correction_speed_mm_per_s(demo.demonstrations);
  ASSERT_GT(speed, 0.0);
  EXPECT_EQ(info["median_correction_speed_mm_per_s"], speed);
  EXPECT_EQ(limited->describe()["max_correction_rate_mm_per_s"], speed);
  // The gate's K can be chosen, for the closed-loop policies only.
  EXPECT_EQ(closed_loop->describe()["K"], 3.0);
  PolicyOptions k;
  k.gate_K = 1.5;
  EXPECT_EQ(make_policy("closed-loop", cycle, base / "policy", k)->describe()["K"], 1.5);
  EXPECT_THROW(make_policy("sensor-joint", cycle, base / "policy", k), InputError);
  // The AAMAS correction interval, for the sensor-joint policy only.
  EXPECT_EQ(make_policy("sensor-joint", cycle, base / "policy")->describe()["correction_interval"],
            1);
  PolicyOptions interval;
  interval.correction_interval = 4;
  EXPECT_EQ(make_policy("sensor-joint", cycle, base / "policy", interval)
                ->describe()["correction_interval"],
            4);
  EXPECT_THROW(make_policy("closed-loop", cycle, base / "policy", interval), InputError);
  const auto db = (base / "db").string();
  r = testing::run_gaitcoach(
      "evaluate --cycle '" + (base / "cycle").string() + "' --policy closed-loop --policy-dir '" +
      (base / "policy").string() +
      "' --gate-k 1.5 --correction-rate 50 --trials 1 --max-seconds 0.5 --db '" + db + "' --out '" +
      (base / "eval").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json evaluation =
      nlohmann::json::parse(std::ifstream(base / "eval" / "evaluation.json"));
  EXPECT_EQ(evaluation["policy_options"]["K"], 1.5) << evaluation.dump();
  EXPECT_EQ(evaluation["policy_options"]["smoothing_window"], 7);
  EXPECT_EQ(evaluation["policy_options"]["max_correction_rate_mm_per_s"], 50.0);
  r = testing::run_gaitcoach("evaluate --cycle '" + (base / "cycle").string() +
                             "' --policy closed-loop-linear --policy-dir '" +
                             (base / "policy").string() + "' --correction-rate -1 --db '" + db +
                             "' --out '" + (base / "eval-bad-rate").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--correction-rate"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "eval-bad-rate"));
  r = testing::run_gaitcoach("evaluate --cycle '" + (base / "cycle").string() +
                             "' --policy open-loop --gate-k 2 --db '" + db + "' --out '" +
                             (base / "eval-open").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--gate-k"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "eval-open"));
  r = testing::run_gaitcoach("evaluate --cycle '" + (base / "cycle").string() +
                             "' --policy sensor-joint --policy-dir '" + (base / "policy").string() +
                             "' --correction-interval 0 --db '" + db + "' --out '" +
                             (base / "eval-interval").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--correction-interval"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "eval-interval"));
  // The sensor-joint model beside it learns from every point.
  const SensorJointModel sj = load_sensor_joint_model(base / "policy" / "sensor_joint.json");
  EXPECT_EQ(sj.points, 80u);
}

// A demonstration directory through the joints beside make_demos' cycle: at AccX 1.0 the
// teacher raised both hip pitches by 0.1 and 0.3 rad (mean 0.2), at AccX -1.0 lowered them.
std::filesystem::path make_joint_demos(const std::filesystem::path& base, int smoothing_window = 7,
                                       int t_max = 9) {
  DemoDirectory demo;
  demo.interface = DemoInterface::kJoints;
  demo.cycle_dir = "../cycle";
  demo.info["smoothing_window"] = smoothing_window;
  for (int k = 0; k < 20; ++k) {
    HipDemonstration d;
    d.t = k % (t_max + 1);
    d.time_s = 0.02 * k;
    const bool up = k % 2 == 0;
    d.sensors = {up ? 1.0 : -1.0, 0.0};
    d.correction = up ? HipCorrection{0.0, 0.1, 0.0, 0.3} : HipCorrection{0.0, -0.1, 0.0, -0.3};
    demo.joint_demonstrations.push_back(d);
  }
  save_demo_directory(base / "joint-demos", demo);
  return base / "joint-demos";
}

TEST(CliTrain, TheSensorJointModelLearnsFromJointDemonstrationsWhenGiven) {
  const auto base = testing::temp_dir("cli-train-joints");
  const auto demos = make_demos(base);
  const auto joints = make_joint_demos(base);
  const auto r =
      testing::run_gaitcoach("train --demos '" + demos.string() + "' --joint-demos '" +
                             joints.string() + "' --out '" + (base / "policy").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("sensor-joint model on 20 points of the joint demonstrations"),
            std::string::npos)
      << r.out;
  const SensorJointModel sj = load_sensor_joint_model(base / "policy" / "sensor_joint.json");
  EXPECT_EQ(sj.points, 20u);
  EXPECT_NEAR(sj.hip_pitch.correction_rad(1.0), 0.2, 1e-12);
  EXPECT_NEAR(sj.hip_pitch.correction_rad(-1.0), -0.2, 1e-12);
  EXPECT_EQ(sj.hip_roll.correction_rad(0.0), 0.0);
  const nlohmann::json info = load_policy_info(base / "policy");
  EXPECT_NE(info["sensor_joint_from"].get<std::string>().find("joint demonstrations"),
            std::string::npos)
      << info.dump();
  // The LWR policy is still the foot demonstrations'.
  EXPECT_EQ(info["selection_counts"]["total"], 80);

  // Without them, the feet through FK/IK, and policy.json says so.
  ASSERT_EQ(testing::run_gaitcoach("train --demos '" + demos.string() + "' --out '" +
                                   (base / "feet-policy").string() + "'")
                .status,
            0);
  EXPECT_EQ(load_policy_info(base / "feet-policy")["sensor_joint_from"],
            "the foot demonstrations through FK/IK");
}

TEST(CliTrain, JointDemonstrationsInTheWrongPlaceOrOfAnotherWalkAreRefused) {
  const auto base = testing::temp_dir("cli-train-joints-bad");
  const auto demos = make_demos(base);
  const auto joints = make_joint_demos(base);
  const auto train = [&](const std::string& args, const std::string& out) {
    return testing::run_gaitcoach("train " + args + " --out '" + (base / out).string() + "'");
  };
  const auto expect_refused = [&](const testing::RunResult& r, const std::string& out,
                                  const std::string& mentions) {
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(mentions), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(base / out));
  };
  // Joint demonstrations given as the foot ones, and the other way round.
  expect_refused(train("--demos '" + joints.string() + "'", "p1"), "p1", "--joint-demos");
  expect_refused(
      train("--demos '" + demos.string() + "' --joint-demos '" + demos.string() + "'", "p2"), "p2",
      "foot demonstrations");
  // S smoothed over another window than the foot demonstrations'.
  const auto other_window = make_joint_demos(base / "w", 5);
  expect_refused(
      train("--demos '" + demos.string() + "' --joint-demos '" + other_window.string() + "'", "p3"),
      "p3", "over 5 control cycles");
  // Recorded on a longer cycle: a t beyond this one's T = 10.
  const auto longer = make_joint_demos(base / "t", 7, 12);
  expect_refused(
      train("--demos '" + demos.string() + "' --joint-demos '" + longer.string() + "'", "p4"), "p4",
      "joint_demonstrations.csv");
  expect_refused(
      train("--demos '" + demos.string() + "' --joint-demos '" + (base / "none").string() + "'",
            "p5"),
      "p5", "none");
}

TEST(CliTrain, BadInputIsOneSentenceAndExitStatus2) {
  const auto base = testing::temp_dir("cli-train-bad");
  auto r = testing::run_gaitcoach("train --demos '" + (base / "none").string() + "' --out '" +
                                  (base / "p").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("none"), std::string::npos) << r.err;
  const auto demos = make_demos(base);
  r = testing::run_gaitcoach("train --demos '" + demos.string() + "' --out '" +
                             (base / "p").string() + "' --min-recovery 2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--min-recovery"), std::string::npos) << r.err;
  // A demo.json whose smoothing window is no window: named, nothing written.
  const auto odd = make_demos(base / "odd", 2.5);
  r = testing::run_gaitcoach("train --demos '" + odd.string() + "' --out '" +
                             (base / "odd-policy").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("demo.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smoothing_window"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "odd-policy"));
  // Demonstrations smoothed over 7 cycles of a cycle with no model of readings so smoothed:
  // nothing to judge their deviations against.
  const auto unsmoothed = make_demos(base / "unsmoothed", 7, false);
  r = testing::run_gaitcoach("train --demos '" + unsmoothed.string() + "' --out '" +
                             (base / "unsmoothed-policy").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("demo.json: the demonstrations smooth S over 7"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--smoothing 7"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "unsmoothed-policy"));
  // A policy directory without the teacher's speed cannot give closed-loop-limited.
  {
    const auto p = base / "p-speed";
    ASSERT_EQ(
        testing::run_gaitcoach("train --demos '" + demos.string() + "' --out '" + p.string() + "'")
            .status,
        0);
    nlohmann::json info = nlohmann::json::parse(std::ifstream(p / "policy.json"));
    info.erase("median_correction_speed_mm_per_s");
    std::ofstream(p / "policy.json") << info.dump();
    const CycleDirectory cycle = load_cycle_directory(base / "cycle");
    try {
      make_policy("closed-loop-limited", cycle, p);
      FAIL() << "closed-loop-limited without the speed was built";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("median_correction_speed_mm_per_s"), std::string::npos)
          << e.what();
    }
    EXPECT_NO_THROW(make_policy("closed-loop", cycle, p));
  }
  std::ofstream(demos / "demo.json") << R"({"points": 80})";
  r = testing::run_gaitcoach("train --demos '" + demos.string() + "' --out '" +
                             (base / "p").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cycle_dir"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(base / "p"));
}

}  // namespace
}  // namespace gaitcoach
