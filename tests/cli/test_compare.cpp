// `gaitcoach compare`: two policies trial by trial on the same seeds, from evaluation folders.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "reports/evaluation_io.hpp"
#include "reports/paired.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

Evaluation evaluation(const std::string& policy, std::uint64_t first_seed,
                      const std::vector<double>& distances, double course_cm = 1130.0) {
  Evaluation e;
  e.policy = policy;
  e.engine = "sine";
  e.course_cm = course_cm;
  e.seed = first_seed;
  e.uncertainty = "default";
  for (std::size_t i = 0; i < distances.size(); ++i) {
    TrialResult t;
    t.seed = first_seed + i;
    t.distance_cm = distances[i];
    t.fell = distances[i] < course_cm;
    e.trials.push_back(t);
  }
  return e;
}

TEST(CliCompare, PoolsEvaluationsPairsThemBySeedAndWritesTheTestsAsJson) {
  const fs::path base = testing::temp_dir("cli-compare");
  const auto ol1 = evaluation("open-loop", 1001, {100, 200, 300, 400});
  const auto ol2 = evaluation("open-loop", 7001, {50, 1130});
  const auto cl1 = evaluation("closed-loop", 1001, {150, 202, 1130, 100});
  const auto cl2 = evaluation("closed-loop", 7001, {80, 1130});
  write_evaluation(base / "ol1", ol1);
  write_evaluation(base / "ol2", ol2);
  write_evaluation(base / "cl1", cl1);
  write_evaluation(base / "cl2", cl2);
  const auto r = testing::run_gaitcoach(
      "compare --baseline '" + (base / "ol1").string() + "' --baseline '" +
      (base / "ol2").string() + "' --candidate '" + (base / "cl1").string() + "' --candidate '" +
      (base / "cl2").string() + "' --json '" + (base / "c.json").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<TrialResult> a = ol1.trials;
  a.insert(a.end(), ol2.trials.begin(), ol2.trials.end());
  std::vector<TrialResult> b = cl1.trials;
  b.insert(b.end(), cl2.trials.begin(), cl2.trials.end());
  const PairedComparison c = compare_paired(a, b, kDefaultTieCm, ol1.course_cm);
  EXPECT_EQ(c.pairs, 6);
  EXPECT_THAT(r.out, HasSubstr("sine open-loop (2 evaluations, 6 trials)"));
  EXPECT_THAT(r.out, HasSubstr("paired by seed: 6 trials\n"));
  EXPECT_THAT(
      r.out, HasSubstr("further in " + std::to_string(c.further) + ", shorter in " +
                       std::to_string(c.shorter) + ", within 5.0 cm in " + std::to_string(c.tied)));
  const auto j = nlohmann::json::parse(testing::read_file(base / "c.json"));
  EXPECT_EQ(j["pairs"], 6);
  EXPECT_EQ(j["further"], c.further);
  EXPECT_EQ(j["finished_only_candidate"], c.finished_only_candidate);
  EXPECT_DOUBLE_EQ(j["distance_sign_test"]["p_two_sided"].get<double>(), c.distance.p_two_sided);
  EXPECT_DOUBLE_EQ(j["median_candidate_cm"].get<double>(), c.median_candidate_cm);
}

TEST(CliCompare, EvaluationsOfAnotherCourseAreRefusedAndNothingIsWritten) {
  const fs::path base = testing::temp_dir("cli-compare-course");
  write_evaluation(base / "a", evaluation("open-loop", 1, {100, 200}));
  write_evaluation(base / "b", evaluation("closed-loop", 1, {100, 200}, 200.0));
  const auto r = testing::run_gaitcoach("compare --baseline '" + (base / "a").string() +
                                        "' --candidate '" + (base / "b").string() + "' --json '" +
                                        (base / "c.json").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot pair trials by seed"));
  EXPECT_THAT(r.err, HasSubstr("different courses (1130 and 200 cm)"));
  EXPECT_FALSE(fs::exists(base / "c.json"));
}

TEST(CliCompare, AMissingSideOrABadToleranceIsAClearError) {
  const fs::path base = testing::temp_dir("cli-compare-flags");
  write_evaluation(base / "a", evaluation("open-loop", 1, {100, 200}));
  const std::string a = "'" + (base / "a").string() + "'";
  auto r = testing::run_gaitcoach("compare --baseline " + a);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--candidate EVAL_DIR"));
  r = testing::run_gaitcoach("compare --baseline " + a + " --candidate " + a + " --tie-cm -2");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--tie-cm must be a number >= 0, got -2"));
  r = testing::run_gaitcoach("compare --baseline " + a + " --candidate '" +
                             (base / "none").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("none: missing (not an evaluation directory?)"));
}

TEST(CliCompare, AWalkThatDriftedFarBackIsComparedAndOneFasterThanAWalkIsRefused) {
  // A trial that walks backwards for its whole time limit (MuJoCo's open loop did: -20.8 m in
  // 600 s) is a result like any other; 1 km back in the same time is no walk.
  const fs::path base = testing::temp_dir("cli-compare-back");
  Evaluation back = evaluation("open-loop", 1, {-2080.0, 300.0});
  back.trials[0].time_s = 600.0;
  back.trials[0].fell = false;
  write_evaluation(base / "back", back);
  write_evaluation(base / "ahead", evaluation("advised", 1, {400.0, 500.0}));
  const std::string back_dir = "'" + (base / "back").string() + "'";
  auto r = testing::run_gaitcoach("compare --baseline " + back_dir + " --candidate '" +
                                  (base / "ahead").string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;

  back.trials[0].distance_cm = -100000.0;
  write_evaluation(base / "too-far", back);
  r = testing::run_gaitcoach("compare --baseline '" + (base / "too-far").string() +
                             "' --candidate '" + (base / "ahead").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("trial 0: distance_cm = -100000.0 is farther back than a walk of "
                               "1 m/s goes in its 600.0 s"));
}

}  // namespace
}  // namespace gaitcoach
