// `gaitcoach tune`: candidates on the tuning seeds only, the same choice at any thread count,
// and a --param that is not right refused in one sentence.
#include "controller/evaluation/tune.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <set>

#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;

using testing::kCycle_s;

// Walks forward at 0.1 m/s with the torso rolled 0.1 rad, and falls sooner the further the
// commanded left hip roll is from 0.03 rad: a hand-tuned B of 0.03 (A = 0) walks furthest.
class HipRollRobot : public ObservedRobot {
 public:
  explicit HipRollRobot(std::uint64_t seed) : seed_(seed) {}
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = time_s_ = static_cast<double>(reads_++) * kCycle_s;
    f.torso_angle_rad = {0.1, 0.0};
    return f;
  }
  void write(const JointCommand& c) override { hip_roll_rad_ = c.position_rad[LHipRoll]; }
  double cycle_s() const override { return kCycle_s; }
  Observation observe() const override {
    Observation o;
    o.time_s = time_s_;
    o.torso_position_m = {0.1 * time_s_, 0.0, 0.3};
    const double fall_s = 2.0 + 0.25 * static_cast<double>(seed_ % 4) +
                          100.0 * std::max(0.0, 0.05 - std::abs(hip_roll_rad_ - 0.03));
    o.fallen = time_s_ >= fall_s;
    return o;
  }

 private:
  std::uint64_t seed_;
  double time_s_ = 0.0;
  long reads_ = 0;
  double hip_roll_rad_ = 0.0;
};

struct SeedLog {
  std::mutex mutex;
  std::multiset<std::uint64_t> seeds;
};

RobotFactory logging_factory(SeedLog& log) {
  return [&log](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    std::lock_guard lock(log.mutex);
    log.seeds.insert(seed);
    return std::make_unique<HipRollRobot>(seed);
  };
}

CycleDirectory still_cycle() {
  CycleDirectory c;
  c.cycle.timestep_s = kCycle_s;
  c.cycle.commands.assign(10, JointArray<double>{});
  c.sensors = testing::still_sensor_model(10);
  return c;
}

TuneSpec hand_tuned_spec(int threads) {
  TuneSpec spec;
  spec.policy = "hand-tuned";
  spec.parameters = {parse_tune_parameter("hand-tuned", "a_roll=0"),
                     parse_tune_parameter("hand-tuned", "b_roll_rad=0,0.03,0.06")};
  spec.evaluation.trials = 6;
  spec.evaluation.seed = 4001;
  spec.evaluation.course_m = 10.0;  // nobody finishes: the median decides
  spec.evaluation.threads = threads;
  return spec;
}

TEST(Tune, ChoosesTheBestCandidateTheSameAtOneAndTwoThreads) {
  SeedLog log1, log2;
  const CycleDirectory cycle = still_cycle();
  const TuneResult one = run_tune(cycle, logging_factory(log1), hand_tuned_spec(1));
  const TuneResult two = run_tune(cycle, logging_factory(log2), hand_tuned_spec(2));
  ASSERT_EQ(one.rows.size(), 3u);
  ASSERT_EQ(two.rows.size(), 3u);
  for (std::size_t r = 0; r < one.rows.size(); ++r) {
    EXPECT_EQ(one.rows[r].values, two.rows[r].values);
    ASSERT_EQ(one.rows[r].evaluation.trials.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(one.rows[r].evaluation.trials[i].distance_cm,
                two.rows[r].evaluation.trials[i].distance_cm);
      EXPECT_EQ(one.rows[r].evaluation.trials[i].seed, 4001 + i);
    }
  }
  EXPECT_EQ(one.chosen, two.chosen);
  EXPECT_EQ(one.rows[one.chosen].values[1], (std::pair<std::string, double>{"b_roll_rad", 0.03}));
  EXPECT_GT(one.rows[1].summary.median_cm, one.rows[0].summary.median_cm + 20);
  EXPECT_EQ(one.tuning_seeds, (std::pair<std::uint64_t, std::uint64_t>{4001, 4006}));
  const auto j = to_json(one, hand_tuned_spec(1));
  EXPECT_EQ(j["tuning_seeds"], nlohmann::json({4001, 4006}));
  EXPECT_EQ(j["choice"]["values"]["b_roll_rad"], 0.03);
  EXPECT_EQ(j["rows"].size(), 3u);
  EXPECT_THAT(j["objective"].get<std::string>(), HasSubstr("finished, then the highest median"));
}

TEST(Tune, NeverEvaluatesASeedOutsideTheTuningRange) {
  SeedLog log;
  TuneSpec spec = hand_tuned_spec(2);
  spec.evaluation_seeds = {{1001, 1100}};
  run_tune(still_cycle(), logging_factory(log), spec);
  ASSERT_FALSE(log.seeds.empty());
  for (std::uint64_t s : log.seeds) {
    EXPECT_GE(s, 4001u);
    EXPECT_LE(s, 4006u);
  }
  // Tuning seeds that reach into the evaluation's range are refused before any trial.
  SeedLog none;
  spec.evaluation.seed = 1095;
  try {
    run_tune(still_cycle(), logging_factory(none), spec);
    FAIL() << "overlapping seeds were tuned on";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1095-1100 overlap the evaluation seeds 1001-1100"));
  }
  EXPECT_TRUE(none.seeds.empty());
}

TEST(Tune, CoordinateSearchEvaluatesEachCombinationOnce) {
  SeedLog log;
  TuneSpec spec = hand_tuned_spec(1);
  spec.parameters = {parse_tune_parameter("hand-tuned", "a_roll=0,0.3"),
                     parse_tune_parameter("hand-tuned", "b_roll_rad=0,0.03,0.06")};
  spec.search = TuneSearch::kCoordinate;
  const TuneResult r = run_tune(still_cycle(), logging_factory(log), spec);
  // From (0, 0): a over 0, 0.3 gives (0.3, 0), whose 0.3 x 0.1 rad of roll is the best 0.03;
  // b over 0, 0.03, 0.06 at a = 0.3 changes nothing, nor does a second pass, which finds every
  // combination it asks for already evaluated.
  std::set<std::vector<std::pair<std::string, double>>> distinct;
  for (const auto& row : r.rows) EXPECT_TRUE(distinct.insert(row.values).second);
  EXPECT_EQ(r.rows.size(), 4u);
  const auto& best = r.rows[r.chosen].values;
  EXPECT_EQ(best[0].second, 0.3);
  EXPECT_EQ(best[1].second, 0.0);
}

TEST(Tune, ABadParamIsRefusedInOneSentence) {
  const auto refused = [](const std::string& policy, const std::string& text) {
    try {
      parse_tune_parameter(policy, text);
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      return m;
    }
    ADD_FAILURE() << text << " was accepted";
    return std::string();
  };
  EXPECT_THAT(refused("hand-tuned", "a_roll"), HasSubstr("expected NAME=V1,V2"));
  EXPECT_THAT(refused("hand-tuned", "a_roll="), HasSubstr("no values"));
  EXPECT_THAT(refused("hand-tuned", "a_roll=0.1,x"), HasSubstr("'x' is not a number"));
  EXPECT_THAT(refused("hand-tuned", "a_roll=0.1,0.1"), HasSubstr("given twice"));
  EXPECT_THAT(refused("hand-tuned", "K=1,2"), HasSubstr("no such parameter"));
  EXPECT_THAT(refused("sensor-joint", "correction_interval=2,2.5"),
              HasSubstr("not a whole number"));
  EXPECT_THAT(refused("closed-loop", "K=0,1"), HasSubstr("must be above 0"));
  EXPECT_THAT(refused("open-loop", "K=1"), HasSubstr("has none to tune"));
  EXPECT_EQ(parse_tune_parameter("closed-loop", "K=1,2.5,3").values,
            (std::vector<double>{1, 2.5, 3}));
}

TEST(Tune, SeedRanges) {
  EXPECT_TRUE(seed_ranges_overlap({1, 10}, {10, 20}));
  EXPECT_FALSE(seed_ranges_overlap({1, 10}, {11, 20}));
  EXPECT_TRUE(seed_ranges_overlap({5, 6}, {1, 100}));
  EXPECT_EQ(parse_seed_range("1001-1100", "--x"),
            (std::pair<std::uint64_t, std::uint64_t>{1001, 1100}));
  EXPECT_EQ(parse_seed_range("7", "--x"), (std::pair<std::uint64_t, std::uint64_t>{7, 7}));
  EXPECT_THROW(parse_seed_range("9-3", "--x"), InputError);
  EXPECT_THROW(parse_seed_range("a-3", "--x"), InputError);
}

}  // namespace
}  // namespace gaitcoach
