// `evaluate --executor slurm` on a real one-node Slurm cluster, which ctest brings up for these
// tests (scripts/slurm-single-node, the fixture in tests/CMakeLists.txt) and takes down after:
// three shards as a job array equal the local run byte for byte; a shard killed mid-run is
// submitted again and the result is still equal; a shard that always dies ends the run with an
// error naming it and its log, and no merged output; a run sent SIGTERM cancels its job.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class SlurmShards : public ::testing::Test {
 protected:
  void SetUp() override {
    // The cluster ctest brought up (fixture slurm_cluster); sbatch and squeue find it here.
    setenv("SLURM_CONF", GAITCOACH_SLURM_CONF, 1);
    ASSERT_TRUE(std::filesystem::exists(GAITCOACH_SLURM_CONF))
        << "no cluster: run by ctest, whose slurm.cluster_up brings it up";
    base_ = testing::temp_dir("slurm-shards");
    cycle_ = testing::save_stepping_cycle(base_);
    db_ = base_ / "gaitcoach.db";
  }
  // Six short trials, every cycle recorded; one CPU a shard, so the two-core node runs two
  // shards at once and a third waits.
  std::vector<std::string> flags(const fs::path& out) const {
    return {
        "evaluate",      "--cycle",    cycle_.string(), "--trials", "6",         "--course", "0.5",
        "--max-seconds", "1",          "--record",      "full",     "--threads", "1",        "--db",
        db_.string(),    "--scenario", "slurm",         "--out",    out.string()};
  }
  testing::RunResult run(const fs::path& out, const std::string& extra) const {
    return testing::run_gaitcoach(testing::shell_join(flags(out)) + " " + extra, 600.0);
  }
  // Three shards through Slurm, one resubmission allowed, with the test hook
  // GAITCOACH_SHARD_DIES=`dies` (shard K kills itself as its first trial ends on its first A
  // attempts); sbatch hands the job this process's environment.
  testing::RunResult run_dying(const fs::path& out, const char* dies) const {
    setenv("GAITCOACH_SHARD_DIES", dies, 1);
    auto r = run(out, "--shards 3 --executor slurm --retries 1");
    unsetenv("GAITCOACH_SHARD_DIES");
    return r;
  }
  std::map<std::string, std::string> local_run() {
    const auto r = run(base_ / "local", "");
    EXPECT_EQ(r.status, 0) << r.err;
    return testing::output_files(base_ / "local");
  }

  fs::path base_, cycle_, db_;
};

TEST_F(SlurmShards, ThreeShardsAsAJobArrayEqualTheLocalRun) {
  const auto expected = local_run();
  ASSERT_EQ(expected.size(), 8u);
  const fs::path out = base_ / "slurm";
  const auto r = run(out, "--shards 3 --executor slurm");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::output_files(out), expected);
  EXPECT_THAT(r.err, HasSubstr("slurm: 3/3 shards done, 0 running, 0 pending, 0 failed"));
  // The job script is kept, with what it asked for, and a log per shard.
  const std::string script = testing::read_file(out / "slurm" / "evaluate.sbatch");
  EXPECT_THAT(script, HasSubstr("#SBATCH --cpus-per-task=1"));
  EXPECT_THAT(script, HasSubstr("#SBATCH --mem="));
  EXPECT_THAT(script, HasSubstr("#SBATCH --time="));
  int logs = 0;
  for (const auto& e : fs::directory_iterator(out / "slurm")) {
    logs += e.path().extension() == ".log" ? 1 : 0;
  }
  EXPECT_EQ(logs, 3);
}

TEST_F(SlurmShards, AShardKilledMidRunIsSubmittedAgainAndTheResultIsStillEqual) {
  const auto expected = local_run();
  const fs::path out = base_ / "killed";
  const auto r = run_dying(out, "1:1");  // shard 1, on its first attempt
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("slurm: shard 1 (job"));
  EXPECT_THAT(r.err, HasSubstr("submitting it again (attempt 2 of 2)"));
  EXPECT_EQ(testing::output_files(out), expected);
}

TEST_F(SlurmShards, AShardThatAlwaysFailsEndsInAnErrorNamingItAndNoMergedOutput) {
  const fs::path out = base_ / "failing";
  const auto r = run_dying(out, "2:99");  // shard 2, on every attempt
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 of 3 shards failed: shard 2 (2 attempts; log "));
  EXPECT_FALSE(fs::exists(out / "evaluation.json"));
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
  // The log it names is there.
  std::smatch log;
  ASSERT_TRUE(std::regex_search(r.err, log, std::regex("log ([^ )]+\\.log)"))) << r.err;
  EXPECT_TRUE(fs::exists(log[1].str())) << log[1].str();
}

TEST_F(SlurmShards, ATerminatedRunCancelsItsJobAndDiesOfTheSignal) {
  const fs::path out = base_ / "terminated";
  const fs::path err = base_ / "terminated.err";
  // The job may not start for two minutes (--begin), so it is still queued when the run is sent
  // SIGTERM, as a nightly job runner or Ctrl-C (SIGINT) would end it.
  std::vector<std::string> command = flags(out);
  command.insert(command.begin(), GAITCOACH_BINARY);
  for (const char* a : {"--shards", "3", "--executor", "slurm", "--slurm-arg=--begin=now+120"}) {
    command.emplace_back(a);
  }
  const std::string script = testing::shell_join(command) + " >/dev/null 2>'" + err.string() +
                             "' & p=$!; for i in $(seq 300); do grep -q 'submitted job' '" +
                             err.string() + "' && break; sleep 0.1; done; kill -TERM $p; wait $p";
  const fs::path script_file = base_ / "terminate.sh";
  {
    std::ofstream file(script_file);
    file << script << "\n";
  }
  const int raw = std::system(("bash '" + script_file.string() + "'").c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 128 + SIGTERM);  // bash's status of a child killed by SIGTERM
  const std::string text = testing::read_file(err);
  std::smatch job;
  ASSERT_TRUE(std::regex_search(text, job, std::regex("submitted job ([0-9]+)"))) << text;
  EXPECT_THAT(text, HasSubstr("slurm: Terminated: cancelled job " + job[1].str() +
                              "; the shards done are kept in"));
  EXPECT_FALSE(fs::exists(out / "evaluation.json"));
  // Every task of the job is cancelled: none pending or running on the cluster.
  const std::string squeue =
      "squeue --noheader --array --states=all --jobs=" + job[1].str() + " --format=%t 2>&1";
  FILE* pipe = ::popen(squeue.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string states;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) states += buffer;
  ::pclose(pipe);
  EXPECT_THAT(states, ::testing::MatchesRegex("(CA[[:space:]]*)+")) << states;
}

}  // namespace
}  // namespace gaitcoach
