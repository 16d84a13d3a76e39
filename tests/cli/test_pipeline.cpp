#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "controller/advice/advice_operators.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::run_gaitcoach;
using testing::temp_dir;

// The papers' whole study, unattended, in its smoke size: every phase runs and leaves its
// artefacts, and every policy of the study is evaluated on the same seeds.
TEST(Pipeline, QuickRunGoesThroughEveryPhaseAndEvaluatesEveryPolicy) {
  const auto dir = temp_dir("pipeline_quick");
  const auto r = run_gaitcoach("pipeline --quick --threads 2 --out " + (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.err;

  std::ifstream in(dir / "run/summary.json");
  ASSERT_TRUE(in) << "no summary.json";
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["course_cm"].get<double>(), 200.0);
  std::set<std::string> labels;
  for (const auto& p : summary["policies"]) {
    labels.insert(p["label"].get<std::string>());
    EXPECT_EQ(p["trials"].get<int>(), 3) << p["label"];
    ASSERT_EQ(p["distances_cm"].size(), 3u) << p["label"];
    for (const auto& d : p["distances_cm"]) {
      EXPECT_GE(d.get<double>(), -50.0) << p["label"];
      EXPECT_LE(d.get<double>(), 200.0) << p["label"];
    }
    EXPECT_LE(p["min_cm"].get<double>(), p["median_cm"].get<double>());
    EXPECT_LE(p["median_cm"].get<double>(), p["max_cm"].get<double>());
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / p["evaluation"].get<std::string>() /
                                        "evaluation.json"))
        << p["label"];
  }
  const std::set<std::string> expected{"zmp-open-loop",
                                       "sine-open-loop",
                                       "zmp-advised",
                                       "zmp-closed-loop",
                                       "zmp-closed-loop-limited",
                                       "zmp-sensor-joint",
                                       "zmp-sensor-joint-tuned",
                                       "zmp-hand-tuned",
                                       "sine-closed-loop",
                                       "sine-closed-loop-limited",
                                       "sine-sensor-joint",
                                       "sine-sensor-joint-tuned"};
  EXPECT_EQ(labels, expected);
  // The two seed ranges, apart; every choice made on the tuning seeds.
  EXPECT_EQ(summary["tuning_seeds"], nlohmann::json({2001, 2002}));
  EXPECT_EQ(summary["evaluation_seeds"], nlohmann::json({1001, 1003}));
  for (const char* label :
       {"zmp-closed-loop-window", "zmp-sensor-joint-interval", "zmp-hand-tuned"}) {
    ASSERT_TRUE(summary["tuned"].contains(label)) << label;
    std::ifstream in(dir / "run/tuning" / label / "tune.json");
    ASSERT_TRUE(in) << label;
    EXPECT_EQ(nlohmann::json::parse(in)["tuning_seeds"], nlohmann::json({2001, 2002})) << label;
  }
  // The sensor-joint policy also at the correction interval tune chose.
  {
    std::ifstream in(dir / "run/evaluations/zmp-sensor-joint-tuned/evaluation.json");
    ASSERT_TRUE(in);
    const auto e = nlohmann::json::parse(in);
    EXPECT_EQ(e["policy"], "sensor-joint");
    EXPECT_EQ(e["policy_options"]["correction_interval"],
              summary["tuned"]["zmp-sensor-joint-interval"]["choice"]["correction_interval"])
        << e["policy_options"].dump();
    EXPECT_EQ(e["evaluation_seeds"], nlohmann::json({1001, 1003}));
    // The simulation's steps, as evaluate records them, so compare can tell runs apart.
    EXPECT_DOUBLE_EQ(e["physics_dt_s"].get<double>(), 0.001);
    EXPECT_DOUBLE_EQ(e["control_dt_s"].get<double>(), 0.02);
  }
  for (const auto& p : summary["policies"]) {
    // Every corrected sine walk is the transfer: a policy learned on the ZMP cycle.
    if (p["engine"] == "sine" && p["label"] != "sine-open-loop") {
      EXPECT_EQ(p["trained_on"], "zmp") << p["label"];
    }
    if (p["label"] == "zmp-open-loop") {
      EXPECT_TRUE(p["trained_on"].is_null());
    }
  }

  // Phase 2: the advice log replays onto the ZMP cycle to give the advised cycle.
  std::ifstream advice_in(dir / "run/advice/advice.json");
  ASSERT_TRUE(advice_in);
  const auto advice = nlohmann::json::parse(advice_in);
  ASSERT_TRUE(advice["rounds"].is_array());
  // Round 0 is the captured cycle; --quick allows two rounds of advice after it.
  ASSERT_GE(advice["rounds"].size(), 1u);
  EXPECT_LE(advice["rounds"].size(), 3u);
  EXPECT_TRUE(advice["rounds"][0]["operator"].is_null());
  const CycleDirectory zmp = load_cycle_directory(dir / "run/cycles/zmp");
  const CycleDirectory advised = load_cycle_directory(dir / "run/cycles/zmp-advised");
  const WalkCycle replayed =
      apply_all(zmp.cycle, advice_list_from_json(advice["advice"], "advice.json"));
  ASSERT_EQ(replayed.T(), advised.cycle.T());
  for (int t = 0; t < replayed.T(); ++t) {
    for (const auto& info : joint_table()) {
      EXPECT_NEAR(replayed.at(t)[info.joint], advised.cycle.at(t)[info.joint], 1e-9);
    }
  }

  // Phase 3: demonstrations recorded and a policy trained on them.
  EXPECT_TRUE(std::filesystem::exists(dir / "run/demos/zmp/demonstrations.csv"));
  // The teacher corrected knowing the walk it had watched in phase 2, when it walked well there.
  std::ifstream demo_in(dir / "run/demos/zmp/demo.json");
  ASSERT_TRUE(demo_in);
  const auto demo = nlohmann::json::parse(demo_in);
  EXPECT_EQ(demo["teacher_watch"]["runs"], advice["trials_per_round"])
      << demo["teacher_watch"].dump();
  EXPECT_EQ(demo["teacher_watch"]["first_seed"], advice["seed"]);
  EXPECT_EQ(demo["teacher_parameters"]["lean_reference_pitch_rad"].is_number(),
            demo["teacher_watch"]["walking_s"].get<double>() > 0)
      << demo["teacher_parameters"].dump();
  std::ifstream policy_in(dir / "run/policies/zmp/policy.json");
  ASSERT_TRUE(policy_in);
  const auto policy = nlohmann::json::parse(policy_in);
  EXPECT_EQ(policy["policy"], "lwr");
  EXPECT_GT(policy["selection_counts"]["total"].get<int>(), 1000);  // a minute at 50 Hz
  EXPECT_TRUE(std::filesystem::exists(dir / "run/policies/zmp/sensor_joint.json"));
  // The same teacher through the joints, on the same seeds, for the sensor-joint policy.
  const DemoDirectory joints = load_demo_directory(dir / "run/demos/zmp-joints");
  EXPECT_EQ(joints.interface, DemoInterface::kJoints);
  EXPECT_EQ(joints.info["seed"], demo["seed"]);
  EXPECT_EQ(joints.info["teacher_parameters"]["lean_reference_pitch_rad"],
            demo["teacher_parameters"]["lean_reference_pitch_rad"]);
  EXPECT_GT(joints.joint_demonstrations.size(), 1000u);
  EXPECT_EQ(load_sensor_joint_model(dir / "run/policies/zmp/sensor_joint.json").points,
            joints.joint_demonstrations.size());
  EXPECT_NE(policy["sensor_joint_from"].get<std::string>().find("demos/zmp-joints"),
            std::string::npos)
      << policy["sensor_joint_from"];
}

}  // namespace
}  // namespace gaitcoach
