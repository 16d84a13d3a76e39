// The seed ranges on the command line: tune's --param refused in one line, a tuned choice not
// evaluated on its own tuning seeds, a pipeline whose ranges overlap refused before it starts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "controller/cycle/walk_cycle.hpp"
#include "robot/io/json_file.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

int line_count_of(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CliTune, ABadParamGetsOneClearLineAndExitTwo) {
  const auto base = testing::temp_dir("cli-tune-bad");
  const std::string head = "tune --cycle '" + (base / "none").string() +
                           "' --policy hand-tuned --trials 1 --seed 4001 --out '" +
                           (base / "out").string() + "' ";
  for (const auto& [param, says] : std::vector<std::pair<std::string, std::string>>{
           {"--param a_roll", "expected NAME=V1,V2"},
           {"--param a_roll=", "no values"},
           {"--param a_roll=0.1,zero", "'zero' is not a number"},
           {"--param K=1,2", "no such parameter"},
           {"--param a_roll=0,0", "given twice"},
           {"--param a_roll=0 --param a_roll=1", "given twice"}}) {
    const auto r = testing::run_gaitcoach(head + param);
    EXPECT_EQ(r.status, 2) << param << ": " << r.err;
    EXPECT_EQ(line_count_of(r.err), 1) << param << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("error: --param")) << param;
    EXPECT_THAT(r.err, HasSubstr(says)) << param;
  }
  EXPECT_FALSE(std::filesystem::exists(base / "out"));
}

TEST(CliTune, TunesOnTheTuningSeedsAndEvaluateRefusesToReportThem) {
  const auto base = testing::temp_dir("cli-tune");
  const auto cycle = testing::save_stepping_cycle(base);
  // Two candidates, one trial each, on a course the robot walks in a few seconds.
  auto r = testing::run_gaitcoach("tune --cycle '" + cycle.string() +
                                  "' --policy hand-tuned --param a_roll=0,0.2 --trials 1 --seed "
                                  "4001 --course 0.02 --max-seconds 3 --threads 1 --out '" +
                                  (base / "tuned").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("on seeds 4001-4001"));
  const nlohmann::json tune = read_json_file(base / "tuned" / "tune.json");
  EXPECT_EQ(tune["tuning_seeds"], nlohmann::json({4001, 4001}));
  EXPECT_EQ(tune["rows"].size(), 2u);
  EXPECT_TRUE(tune["choice"]["values"].contains("a_roll"));
  EXPECT_THAT(tune["objective"].get<std::string>(), HasSubstr("most trials finished"));

  const std::string evaluate = "evaluate --cycle '" + cycle.string() +
                               "' --policy hand-tuned --tuned '" + (base / "tuned").string() +
                               "' --trials 2 --course 0.02 --max-seconds 3 --threads 1 --db '" +
                               (base / "h.db").string() + "' --record none ";
  // The tuning seed inside the evaluation's range: refused, nothing written.
  r = testing::run_gaitcoach(evaluate + "--seed 4000 --out '" + (base / "bad").string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(line_count_of(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("evaluation seeds 4000-4001 overlap the tuning seeds 4001-4001"));
  EXPECT_FALSE(std::filesystem::exists(base / "bad"));
  // Beside it: evaluated with the choice, both ranges recorded.
  r = testing::run_gaitcoach(evaluate + "--seed 1001 --out '" + (base / "good").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json e = read_json_file(base / "good" / "evaluation.json");
  EXPECT_EQ(e["evaluation_seeds"], nlohmann::json({1001, 1002}));
  EXPECT_EQ(e["tuning_seeds"], nlohmann::json({4001, 4001}));
  EXPECT_EQ(e["tuned"]["choice"], tune["choice"]["values"]);
  EXPECT_EQ(e["policy_options"]["hip_roll"]["a"], tune["choice"]["values"]["a_roll"]);
  // A choice made for another policy is refused.
  r = testing::run_gaitcoach("evaluate --cycle '" + cycle.string() +
                             "' --policy open-loop --tuned '" + (base / "tuned").string() +
                             "' --seed 1001 --out '" + (base / "other").string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("tuned for the policy hand-tuned, not open-loop"));
}

TEST(CliPipeline, OverlappingSeedRangesAreRefusedBeforeAnythingRuns) {
  const auto base = testing::temp_dir("cli-pipeline-seeds");
  // The tuning seeds are 2001-2010 by default.
  auto r = testing::run_gaitcoach("pipeline --quick --out '" + (base / "run").string() +
                                  "' --evaluation-seed 2001");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(line_count_of(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("evaluation seeds 2001-2003 overlap the tuning seeds"));
  r = testing::run_gaitcoach("pipeline --out '" + (base / "run").string() +
                             "' --tuning-seed 1005 --tuning-trials 3");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("overlap the tuning seeds 1005-1009"));
  EXPECT_FALSE(std::filesystem::exists(base / "run"));
}

}  // namespace
}  // namespace gaitcoach
