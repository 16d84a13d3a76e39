// Shards: `evaluate --shards N` cuts the trials into N ranges of seeds, runs each apart and
// gathers them into exactly the files a run without shards writes; a shard run by hand
// (`--shard K/N`) is gathered and not run again; a shard that dies is run again, one that
// always dies ends the run with an error naming it and no output. The same through Slurm is in
// tests/slurm/.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "reports/history.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// The environment variable NAME set to VALUE while the object lives.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* was = std::getenv(name)) was_ = was;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (was_) {
      setenv(name_, was_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> was_;
};

class CliShards : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = testing::temp_dir("cli-shards");
    cycle_ = testing::save_stepping_cycle(base_);
    db_ = base_ / "gaitcoach.db";
  }
  // Six short trials, every cycle recorded: each trial's CSV is in the comparison.
  std::vector<std::string> flags(const fs::path& out) const {
    return {
        "evaluate",      "--cycle",    cycle_.string(), "--trials", "6",         "--course", "0.5",
        "--max-seconds", "1",          "--record",      "full",     "--threads", "2",        "--db",
        db_.string(),    "--scenario", "shards",        "--out",    out.string()};
  }
  testing::RunResult run(const fs::path& out, const std::string& extra = "") const {
    return testing::run_gaitcoach(testing::shell_join(flags(out)) + " " + extra);
  }
  std::map<std::string, std::string> reference() {
    const auto r = run(base_ / "reference");
    EXPECT_EQ(r.status, 0) << r.err;
    auto files = testing::output_files(base_ / "reference");
    EXPECT_EQ(files.size(), 8u);  // evaluation.json, trials.csv, six trials/trial_NNN.csv
    return files;
  }

  fs::path base_, cycle_, db_;
};

TEST_F(CliShards, ShardedLocallyTheOutputIsByteForByteTheUnshardedRuns) {
  const auto expected = reference();
  for (int n : {2, 4, 6}) {  // 4: shards of one and two trials
    const fs::path out = base_ / ("sharded-" + std::to_string(n));
    const auto r = run(out, "--shards " + std::to_string(n));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(testing::output_files(out), expected) << n << " shards";
    EXPECT_FALSE(fs::exists(out / ".shards")) << "the shards' journals are gone once gathered";
    EXPECT_THAT(r.out, HasSubstr("/6 finished the 0.5 m course")) << r.out;
  }
  // The history has each run once, with the reference's trials.
  const History history = History::open(db_);
  const auto runs = history.runs();
  ASSERT_EQ(runs.size(), 4u);
  const Evaluation first = history.load(runs.front().run_id);
  for (const auto& row : runs) {
    const Evaluation e = history.load(row.run_id);
    ASSERT_EQ(e.trials.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_EQ(e.trials[i].distance_cm, first.trials[i].distance_cm);
  }
}

TEST_F(CliShards, ShardsRunByHandAreGatheredAndNotRunAgain) {
  const auto expected = reference();
  const fs::path out = base_ / "by-hand";
  for (const char* k : {"0/3", "2/3"}) {
    const auto r = run(out, std::string("--shard ") + k);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, StartsWith(std::string("shard ") + k));
  }
  const auto shard2 = run(out, "--shard 2/3");
  EXPECT_THAT(shard2.out, HasSubstr("trials 4-5 (seeds 5-6) done")) << shard2.out;
  EXPECT_FALSE(fs::exists(out / "evaluation.json")) << "a shard writes no output";
  EXPECT_EQ(History::open(db_).runs().size(), 1u) << "and no history row";

  const auto gathered = run(out, "--shards 3 --resume");
  ASSERT_EQ(gathered.status, 0) << gathered.err;
  EXPECT_THAT(gathered.err, HasSubstr("2 of 3 done already, running 1"));
  EXPECT_EQ(testing::output_files(out), expected);

  // A shard of other flags than the gathering run's is refused, naming the flag.
  const auto other =
      testing::run_gaitcoach(testing::shell_join(flags(base_ / "mixed")) + " --shard 0/2");
  ASSERT_EQ(other.status, 0) << other.err;
  const auto mixed = testing::run_gaitcoach(testing::shell_join(flags(base_ / "mixed")) +
                                            " --shard 1/2 --max-seconds 2");
  EXPECT_EQ(mixed.status, 2);
  EXPECT_THAT(mixed.err, HasSubstr("--max-seconds"));
  EXPECT_EQ(line_count(mixed.err), 1) << mixed.err;
}

TEST_F(CliShards, AShardThatDiesIsRunAgainAndTheResultIsTheSame) {
  const auto expected = reference();
  const fs::path out = base_ / "died-once";
  testing::RunResult r;
  {
    const ScopedEnv dies("GAITCOACH_SHARD_DIES", "1:1");  // shard 1, on its first attempt
    r = run(out, "--shards 3 --retries 1");
  }
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("shard 1/3 ended with status 137, running it again"));
  EXPECT_EQ(testing::output_files(out), expected);
}

TEST_F(CliShards, AShardThatAlwaysDiesEndsNamingItWithNoOutputAndResumeRunsOnlyIt) {
  const auto expected = reference();
  const fs::path out = base_ / "always-dies";
  testing::RunResult r;
  {
    const ScopedEnv dies("GAITCOACH_SHARD_DIES", "1:99");
    r = run(out, "--shards 3 --retries 2");
  }
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("1 of 3 shards failed: shard 1 (3 attempts"));
  EXPECT_THAT(r.err, HasSubstr("no output written"));
  EXPECT_FALSE(fs::exists(out / "evaluation.json"));
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
  EXPECT_EQ(History::open(db_).runs().size(), 1u);

  const auto resumed = run(out, "--shards 3 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_THAT(resumed.err, HasSubstr("2 of 3 done already, running 1"));
  EXPECT_EQ(testing::output_files(out), expected);
}

TEST_F(CliShards, BadShardFlagsGetOneLineExitTwoAndNoOutputFolder) {
  const fs::path out = base_ / "bad";
  for (const std::string extra :
       {"--executor foo", "--shard 3/3", "--shard x", "--shard 1/", "--shard -1/3", "--shards 7",
        "--shards 0", "--shard 0/3 --shards 3", "--shard 0/3 --executor slurm",
        "--slurm-arg --partition=p", "--retries -1"}) {
    const auto r = run(out, extra);
    EXPECT_EQ(r.status, 2) << extra << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << extra << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("error: ")) << extra;
    EXPECT_FALSE(fs::exists(out)) << extra;
  }
}

TEST_F(CliShards, SlurmWithoutSbatchOrWithAJobRefusedGetsOneLineAndLeavesNothing) {
  const fs::path out = base_ / "slurm";
  const fs::path bin = base_ / "bin";
  fs::create_directories(bin);
  {
    // PATH only the empty folder: the test runs the binary by its full path through /bin/sh.
    const ScopedEnv path("PATH", bin.string());
    const auto r = run(out, "--shards 3 --executor slurm");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("sbatch is not on PATH"));
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // A cluster that refuses the job, as sbatch says it.
  for (const char* program : {"sbatch", "squeue"}) {
    std::ofstream script(bin / program);
    script << "#!/bin/sh\necho 'sbatch: error: Batch job submission failed: Invalid partition "
              "name specified' >&2\nexit 1\n";
  }
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  fs::permissions(bin / "squeue", fs::perms::owner_all);
  const ScopedEnv path("PATH", bin.string());
  const auto r = run(out, "--shards 3 --executor slurm --slurm-arg=--partition=nowhere");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sbatch refused the job"));
  EXPECT_THAT(r.err, HasSubstr("Invalid partition name specified"));
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliShards, ATuneGridInShardsWritesTheTuneJsonOfOneRun) {
  // Two candidates, four trials each, cut into three ranges of each candidate's seeds.
  const std::string head = "tune --cycle '" + cycle_.string() +
                           "' --policy hand-tuned --param a_roll=0,0.2 --trials 4 --seed 4001 "
                           "--course 0.05 --max-seconds 2 --threads 2 --out ";
  auto r = testing::run_gaitcoach(head + "'" + (base_ / "tune-one").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  r = testing::run_gaitcoach(head + "'" + (base_ / "tune-three").string() + "' --shards 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::read_file(base_ / "tune-three" / "tune.json"),
            testing::read_file(base_ / "tune-one" / "tune.json"));
  EXPECT_FALSE(fs::exists(base_ / "tune-three" / ".shards"));
  // A coordinate search picks each next candidate from the last one's trials: no shards.
  r = testing::run_gaitcoach(head + "'" + (base_ / "tune-coordinate").string() +
                             "' --shards 2 --search coordinate");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("need --search grid"));
  EXPECT_FALSE(fs::exists(base_ / "tune-coordinate"));
}

TEST_F(CliShards, ARegressMatrixInShardsRecordsEachCellOnceWithTheUnshardedTrials) {
  // A cycle leaning forward falls within a second: two cells of three short trials, each cut
  // into three ranges of seeds.
  testing::save_tipping_matrix(base_, 7);
  const auto regress = [&](const fs::path& out, const std::string& extra) {
    return testing::run_gaitcoach(
        testing::shell_join({"regress", "--scenarios", (base_ / "nightly.yaml").string(), "--db",
                             db_.string(), "--threads", "2", "--out", out.string()}) +
        " " + extra);
  };
  auto r = regress(base_ / "plain", "");
  ASSERT_EQ(r.status, 0) << r.err;
  r = regress(base_ / "sharded", "--shards 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(base_ / "sharded" / ".shards"));
  const History history = History::open(db_);
  const auto runs = history.runs();
  ASSERT_EQ(runs.size(), 4u) << "each cell of each run once";
  for (std::size_t cell = 0; cell < 2; ++cell) {
    const Evaluation plain = history.load(runs[cell].run_id);
    const Evaluation sharded = history.load(runs[2 + cell].run_id);
    ASSERT_EQ(plain.trials.size(), 3u);
    ASSERT_EQ(sharded.trials.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(sharded.trials[i].seed, plain.trials[i].seed);
      EXPECT_EQ(sharded.trials[i].distance_cm, plain.trials[i].distance_cm) << cell << " " << i;
    }
  }
  // A shard needs the folder its trials go to.
  r = testing::run_gaitcoach(
      testing::shell_join({"regress", "--scenarios", (base_ / "nightly.yaml").string(), "--db",
                           db_.string(), "--shard", "0/3"}));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("need --out DIR"));
}

TEST_F(CliShards, AWalkRecordingAndASensitivitySweepInShardsWriteTheFilesOfOneRun) {
  // A walk: each shard writes its own trials' CSVs; gathered, summary.json as one run writes it.
  const auto walk = [&](const fs::path& out, const std::string& extra) {
    return testing::run_gaitcoach(
        testing::shell_join({"walk", "--engine", "zmp", "--distance", "0.1", "--trials", "3",
                             "--threads", "1", "--max-seconds", "5", "--out", out.string()}) +
        " " + extra);
  };
  auto r = walk(base_ / "walk-one", "");
  ASSERT_EQ(r.status, 0) << r.err;
  r = walk(base_ / "walk-three", "--shards 3");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto walked = testing::output_files(base_ / "walk-one");
  EXPECT_EQ(walked.size(), 4u);  // summary.json and three trial CSVs
  EXPECT_EQ(testing::output_files(base_ / "walk-three"), walked);
  EXPECT_FALSE(fs::exists(base_ / "walk-three" / ".shards"));

  // A sweep of two cells, the playback's trials and the engine's, in two shards.
  const auto sweep = [&](const fs::path& out, const std::string& extra) {
    return testing::run_gaitcoach(
        testing::shell_join(testing::short_sensitivity_sweep(cycle_, db_, out)) + " " + extra);
  };

  r = sweep(base_ / "sweep-one", "");
  ASSERT_EQ(r.status, 0) << r.err;
  r = sweep(base_ / "sweep-two", "--shards 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto swept = testing::output_files(base_ / "sweep-one");
  EXPECT_EQ(swept.size(), 3u);  // sensitivity.csv, .json, .png
  EXPECT_EQ(testing::output_files(base_ / "sweep-two"), swept);
  EXPECT_EQ(History::open(db_).runs().size(), 4u) << "each sweep's two cells once";
}

// Shards of the pipeline's evaluations are refused before any work when they cannot be cut.
TEST(CliShardsPipeline, ShardsItCannotCutAreRefusedBeforeAnyWork) {
  const auto dir = testing::temp_dir("pipeline_bad_shards");
  for (const std::string flags : {"--trials 3 --shards 4", "--executor pbs", "--shard 0/2"}) {
    const auto r =
        testing::run_gaitcoach("pipeline --quick " + flags + " --out " + (dir / "run").string());
    EXPECT_EQ(r.status, 2) << flags << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "run")) << flags;
  }
}

}  // namespace
}  // namespace gaitcoach
