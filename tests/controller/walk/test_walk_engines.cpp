#include <gtest/gtest.h>

#include <fstream>

#include "controller/capture/walk_trials.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/walk/walk_engine.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

WalkTrialOutcome walk_one_metre(const std::string& engine, std::uint64_t seed) {
  SimConfig config;
  config.seed = seed;
  SimRobot robot(builtin_nao_model(), config);
  WalkTrialSpec spec;
  spec.engine.engine = engine;
  spec.engine.speed_mps = 0.1;
  spec.engine.cycle_s = robot.cycle_s();
  spec.distance_m = 1.0;
  auto walker = make_walk_engine(spec.engine);
  return run_walk_trial(robot, *walker, spec, seed);
}

class EngineWalks : public ::testing::TestWithParam<std::string> {};

TEST_P(EngineWalks, OneMetreWithoutFallingLikeAWalk) {
  const WalkTrialOutcome o = walk_one_metre(GetParam(), 3);
  EXPECT_FALSE(o.fell) << GetParam() << " fell after " << o.distance_m << " m";
  EXPECT_TRUE(o.completed) << "walked " << o.distance_m << " m";
  EXPECT_GE(o.distance_m, 1.0);
  // A walk, not a shuffle: alternating single-support phases, planted feet, a steady torso.
  EXPECT_GE(o.single_support_phases, 10);
  EXPECT_LT(o.median_foot_slip_mm, 5.0);
  EXPECT_LT(o.torso_height_range_m, 0.03);
  EXPECT_LT(std::abs(o.lateral_drift_m), 0.25);
  // At the speed asked for (0.1 m/s), within a fifth: the knee lead is what gets them there.
  EXPECT_GE(o.mean_speed_mps, 0.08) << GetParam();
  EXPECT_LE(o.mean_speed_mps, 0.12) << GetParam();
}

TEST_P(EngineWalks, StopsAndStands) {
  const WalkTrialOutcome o = walk_one_metre(GetParam(), 4);
  ASSERT_TRUE(o.completed);
  // The last half second is standing: no phase, both feet on the floor (contact is judged per
  // control cycle from the contact impulses, so allow a cycle or two without).
  const std::vector<TrialRecord>& t = o.record;
  ASSERT_GE(t.size(), 25u);
  int left = 0, right = 0;
  for (std::size_t i = t.size() - 25; i < t.size(); ++i) {
    EXPECT_FALSE(t[i].phase);
    ASSERT_TRUE(t[i].seen);
    left += t[i].seen->left_contact ? 1 : 0;
    right += t[i].seen->right_contact ? 1 : 0;
  }
  EXPECT_GE(left, 20);
  EXPECT_GE(right, 20);
}

INSTANTIATE_TEST_SUITE_P(Engines, EngineWalks, ::testing::Values("zmp", "sine"));

TEST(WalkEngine, RefusesUnknownEnginesParametersAndSpeeds) {
  WalkEngineOptions o;
  o.engine = "moonwalk";
  EXPECT_THROW(make_walk_engine(o), InputError);
  o.engine = "zmp";
  o.overrides = {{"step_lenght_m", 0.05}};
  EXPECT_THROW(make_walk_engine(o), InputError);
  o.overrides = nlohmann::json::object();
  o.speed_mps = 1.0;  // 0.5 m steps
  EXPECT_THROW(make_walk_engine(o), InputError);
  o.engine = "sine";
  EXPECT_THROW(make_walk_engine(o), InputError);
  o.speed_mps = 0.1;
  for (const char* engine : {"zmp", "sine"}) {
    o.engine = engine;
    o.overrides = {{"knee_lead_s", -0.01}};
    EXPECT_THROW(make_walk_engine(o), InputError) << engine;
    o.overrides = {{"knee_lead_s", 0.02}};
    EXPECT_NO_THROW(make_walk_engine(o)) << engine;
  }
}

TEST(TrialCsv, RoundTripsExactly) {
  const WalkTrialOutcome o = walk_one_metre("sine", 5);
  const auto dir = testing::temp_dir("trial-csv");
  write_trial_csv(dir / "trial.csv", o.record, TrialCsv::kWalk);
  const CsvTable written = trial_table(o.record, TrialCsv::kWalk);
  const CsvTable back =
      trial_table(read_trial_csv(dir / "trial.csv", TrialCsv::kWalk), TrialCsv::kWalk);
  ASSERT_EQ(back.columns, written.columns);
  ASSERT_EQ(back.rows.size(), written.rows.size());
  for (std::size_t i = 0; i < back.rows.size(); ++i) {
    ASSERT_EQ(back.rows[i], written.rows[i]) << "row " << i;
  }
}

TEST(TrialCsv, BadInputNamesFileLineAndColumn) {
  const auto dir = testing::temp_dir("trial-csv-bad");
  { std::ofstream(dir / "short.csv") << "a,b\n1,2\n3\n"; }
  try {
    read_csv(dir / "short.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv:3"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "word.csv") << "a,b\n1,x\n"; }
  try {
    read_csv(dir / "word.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("column 'b'"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "nan.csv") << "a\nnan\n"; }
  EXPECT_THROW(read_csv(dir / "nan.csv"), InputError);
  EXPECT_THROW(read_csv(dir / "missing.csv"), InputError);
  { std::ofstream(dir / "cols.csv") << "a,b\n1,2\n"; }
  EXPECT_THROW(read_trial_csv(dir / "cols.csv", TrialCsv::kWalk), InputError);
}

}  // namespace
}  // namespace gaitcoach
