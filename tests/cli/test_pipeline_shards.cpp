// The pipeline's evaluations run as shards equal the evaluations run in its own process. Two
// smoke runs of the whole study (about 5 minutes on 2 cores), so it is labelled `long`: `.ci/run`
// runs it after `make test` (`make test-long`), which leaves it out.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::run_gaitcoach;
using testing::temp_dir;

// The same run with every evaluation's trials in two shards (`evaluate --shard K/2` processes,
// the local executor) writes every evaluation byte for byte as the run without shards, in the
// same folder (evaluation.json names its cycle's path), and the same list of policies.
TEST(PipelineShards, EvaluationsInShardsEqualTheEvaluationsOfOneProcess) {
  const auto dir = temp_dir("pipeline_shards");
  const auto plain = run_gaitcoach("pipeline --quick --threads 2 --out " + (dir / "run").string());
  ASSERT_EQ(plain.status, 0) << plain.err;
  std::filesystem::rename(dir / "run", dir / "unsharded");
  const auto sharded =
      run_gaitcoach("pipeline --quick --threads 2 --shards 2 --out " + (dir / "run").string());
  ASSERT_EQ(sharded.status, 0) << sharded.err;

  std::ifstream plain_in(dir / "unsharded/summary.json");
  std::ifstream sharded_in(dir / "run/summary.json");
  ASSERT_TRUE(plain_in && sharded_in);
  const auto plain_summary = nlohmann::json::parse(plain_in);
  const auto sharded_summary = nlohmann::json::parse(sharded_in);
  EXPECT_EQ(sharded_summary["policies"], plain_summary["policies"]);
  ASSERT_EQ(plain_summary["policies"].size(), 12u);
  for (const auto& p : plain_summary["policies"]) {
    const std::string label = p["label"];
    EXPECT_NE(
        sharded.err.find("pipeline: evaluations/" + label + ": 2 shards through --executor local"),
        std::string::npos)
        << label << "\n"
        << sharded.err;
    const auto evaluation = std::filesystem::path(p["evaluation"].get<std::string>());
    const auto files = testing::output_files(dir / "run" / evaluation);
    EXPECT_EQ(files.size(), 5u) << label;  // evaluation.json, trials.csv, three trial files
    EXPECT_EQ(files, testing::output_files(dir / "unsharded" / evaluation)) << label;
    // The shards' bookkeeping is gone once the evaluation is written.
    EXPECT_FALSE(std::filesystem::exists(dir / "run" / evaluation / ".shards")) << label;
    EXPECT_FALSE(std::filesystem::exists(dir / "run" / evaluation / ".resume")) << label;
  }
}

}  // namespace
}  // namespace gaitcoach
