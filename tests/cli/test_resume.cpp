// Killed, then resumed: `evaluate` keeps each trial as it ends, and `--resume` on the same folder
// ends with the files and the history row of an uninterrupted run. Two `evaluate`s appending to
// one history at once lose nothing.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "reports/history.hpp"
#include "robot/joints.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

// Starts `gaitcoach ARGS...` (no shell: the pid is gaitcoach's own), its output to files.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
  }
  std::vector<char*> argv;
  std::string binary = GAITCOACH_BINARY;
  argv.push_back(binary.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(binary.c_str(), argv.data());
  _exit(127);
}

// The trials a run's journal holds (its entries: every JSON file but run.json).
int trials_kept(const fs::path& out) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / ".resume", ec)) {
    const std::string name = e.path().filename().string();
    n += name != "run.json" && e.path().extension() == ".json" ? 1 : 0;
  }
  return n;
}

class CliResume : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = testing::temp_dir("cli-resume");
    cycle_ = testing::save_stepping_cycle(base_);
    db_ = base_ / "gaitcoach.db";
  }
  // Six trials two at a time, every cycle recorded: each trial's CSV is in the comparison.
  std::vector<std::string> flags(const fs::path& out, int trials = 6) const {
    return {"evaluate",
            "--cycle",
            cycle_.string(),
            "--trials",
            std::to_string(trials),
            "--course",
            "0.5",
            "--max-seconds",
            "1",
            "--record",
            "full",
            "--threads",
            "2",
            "--db",
            db_.string(),
            "--scenario",
            "resume",
            "--out",
            out.string()};
  }
  testing::RunResult run(const std::vector<std::string>& args,
                         const std::string& extra = "") const {
    return testing::run_gaitcoach(testing::shell_join(args) + " " + extra);
  }
  // Runs gaitcoach, which kills itself (SIGKILL) half-way through writing a file named `file`.
  testing::RunResult run_killed_writing(const std::string& file,
                                        const std::vector<std::string>& args,
                                        const std::string& extra = "") const {
    setenv("GAITCOACH_KILL_WRITING", file.c_str(), 1);
    testing::RunResult r = run(args, extra);
    unsetenv("GAITCOACH_KILL_WRITING");
    return r;
  }
  std::size_t runs_in_history() const { return History::open(db_).runs().size(); }

  fs::path base_, cycle_, db_;
};

TEST_F(CliResume, KilledAtSeededMomentsThenResumedEndsAsAnUninterruptedRun) {
  const auto reference = run(flags(base_ / "reference"));
  ASSERT_EQ(reference.status, 0) << reference.err;
  const auto expected = testing::output_files(base_ / "reference");
  ASSERT_EQ(expected.size(), 8u);  // evaluation.json, trials.csv, six trials/trial_NNN.csv

  // Each moment: once K trials are kept, up to about a trial's time more (a trial of one
  // simulated second runs in a few hundred milliseconds), then SIGKILL.
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> kept_before(0, 4), extra_ms(0, 300);
  constexpr int kMoments = 4;
  for (int m = 0; m < kMoments; ++m) {
    const int k = kept_before(rng), wait_ms = extra_ms(rng);
    const fs::path out = base_ / ("killed-" + std::to_string(m));
    const pid_t pid = spawn(flags(out), base_ / ("killed-" + std::to_string(m) + ".log"));
    ASSERT_GT(pid, 0);
    int status = 0;
    bool ended_itself = false;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(2);
    while (trials_kept(out) < k) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        ended_itself = true;
        break;
      }
      ASSERT_LT(std::chrono::steady_clock::now(), give_up) << "moment " << m << ": no progress";
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!ended_itself) {
      std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
      ::kill(pid, SIGKILL);
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
    }
    const int kept = trials_kept(out);
    std::cout << "moment " << m << ": killed once " << k << " trials were kept and " << wait_ms
              << " ms more; " << kept << " kept"
              << (WIFSIGNALED(status) ? "" : ", but it had ended itself") << "\n";

    const auto resumed = run(flags(out), "--resume");
    ASSERT_EQ(resumed.status, 0) << "moment " << m << ": " << resumed.err;
    EXPECT_EQ(testing::output_files(out), expected) << "moment " << m;
  }
  // The reference and every resumed run once each, with the reference's trials.
  const History history = History::open(db_);
  const auto runs = history.runs();
  ASSERT_EQ(runs.size(), 1u + kMoments);
  const Evaluation first = history.load(runs.front().run_id);
  for (const auto& r : runs) {
    const Evaluation e = history.load(r.run_id);
    ASSERT_EQ(e.trials.size(), 6u);
    for (std::size_t i = 0; i < e.trials.size(); ++i) {
      EXPECT_EQ(e.trials[i].distance_cm, first.trials[i].distance_cm) << r.run_id << " " << i;
    }
  }
}

TEST_F(CliResume, KilledWritingEvaluationJsonLeavesThePreviousOneWhole) {
  const fs::path out = base_ / "out";
  // Killed writing the first evaluation.json of a folder: none there, not half of one.
  auto r = run_killed_writing("evaluation.json", flags(out, 3));
  EXPECT_EQ(r.status, 128 + SIGKILL) << r.err;
  EXPECT_FALSE(fs::exists(out / "evaluation.json"));
  EXPECT_EQ(runs_in_history(), 0u);
  r = run(flags(out, 3), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("3 of 3 trials kept by the killed run, 0 run now"));
  const std::string previous = testing::read_file(out / "evaluation.json");
  EXPECT_EQ(runs_in_history(), 1u);

  // Killed writing the evaluation.json of a run on other seeds into it: the previous one whole.
  std::vector<std::string> other = flags(out, 3);
  other.insert(other.end(), {"--seed", "7"});
  r = run_killed_writing("evaluation.json", other);
  EXPECT_EQ(r.status, 128 + SIGKILL) << r.err;
  EXPECT_EQ(testing::read_file(out / "evaluation.json"), previous);
  EXPECT_EQ(runs_in_history(), 1u);
  // Resumed, it writes what an uninterrupted run does, and leaves no temporary file behind.
  r = run(other, "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> uninterrupted = flags(base_ / "seed7", 3);
  uninterrupted.insert(uninterrupted.end(), {"--seed", "7"});
  ASSERT_EQ(run(uninterrupted).status, 0);
  EXPECT_EQ(testing::output_files(out), testing::output_files(base_ / "seed7"));
  EXPECT_NE(testing::read_file(out / "evaluation.json"), previous);
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-"))) << e.path();
  }
  EXPECT_EQ(runs_in_history(), 3u);
}

TEST_F(CliResume, KilledAfterItsHistoryRowTheResumedRunIsRecordedOnce) {
  const fs::path out = base_ / "out";
  // Killed in its final write: every trial kept, nothing recorded yet.
  auto r = run_killed_writing("trials.csv", flags(out, 2));
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  // Resumed and killed once its row is in the history, marking the journal finished (a resumed
  // journal's run.json is written only then).
  r = run_killed_writing("run.json", flags(out, 2), "--resume");
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  ASSERT_EQ(runs_in_history(), 1u);
  ASSERT_TRUE(fs::exists(out / "evaluation.json"));
  // Resumed again: the same files, and the row the history holds, not a second one.
  r = run(flags(out, 2), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("run 1 in"));
  EXPECT_EQ(runs_in_history(), 1u);
  ASSERT_EQ(run(flags(base_ / "uninterrupted", 2)).status, 0);
  EXPECT_EQ(testing::output_files(out), testing::output_files(base_ / "uninterrupted"));
}

TEST_F(CliResume, OtherFlagsAreRefusedInOneLineAndTheJournalKept) {
  const fs::path out = base_ / "out";
  auto r = run_killed_writing("trials.csv", flags(out, 2));
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  ASSERT_EQ(trials_kept(out), 2);
  const auto before = testing::read_file(out / ".resume" / "run.json");
  for (const auto& [changed, says] : std::vector<std::pair<std::string, std::string>>{
           {"--trials 3", "--trials 2, not 3"},
           {"--seed 5", "--seed 1, not 5"},
           {"--record path", "--record full, not path"},
           {"--course 0.6", "--course 0.5, not 0.6"}}) {
    std::vector<std::string> args = flags(out, 2);
    // The later of a flag given twice is refused by the parser; drop the one being changed.
    const std::string name = changed.substr(0, changed.find(' '));
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == name) args.erase(args.begin() + i, args.begin() + i + 2);
    }
    r = run(args, changed + " --resume");
    EXPECT_EQ(r.status, 2) << changed << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("error: --resume: '" + out.string() + "' was started with"));
    EXPECT_THAT(r.err, HasSubstr(says)) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(trials_kept(out), 2) << changed;
    EXPECT_EQ(testing::read_file(out / ".resume" / "run.json"), before) << changed;
  }
  // --threads changes nothing in the output: resuming at another thread count is fine.
  std::vector<std::string> args = flags(out, 2);
  args[12] = "1";
  ASSERT_EQ(args[11], "--threads");
  r = run(args, "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("2 of 2 trials kept"));
  EXPECT_EQ(runs_in_history(), 1u);
  // Resumed once more, the finished run runs nothing and records nothing.
  r = run(flags(out, 2), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("finished already"));
  EXPECT_THAT(r.out, HasSubstr("nothing to resume"));
  EXPECT_EQ(runs_in_history(), 1u);
  // Without --resume the journal is replaced: every trial runs again, a run of its own.
  r = run(flags(out, 2));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("kept")));
  EXPECT_EQ(runs_in_history(), 2u);
}

TEST_F(CliResume, WalkKilledThenResumedEndsAsAnUninterruptedRun) {
  const auto walk = [&](const fs::path& out) {
    return std::vector<std::string>{
        "walk",      "--engine", "zmp",           "--distance", "0.1",   "--trials",  "2",
        "--threads", "1",        "--max-seconds", "5",          "--out", out.string()};
  };
  ASSERT_EQ(run(walk(base_ / "reference")).status, 0);
  const auto expected = testing::output_files(base_ / "reference");
  ASSERT_EQ(expected.size(), 3u);  // summary.json, trial_000.csv, trial_001.csv

  // Killed as the second trial ends (keeping it), then again writing summary.json.
  const fs::path out = base_ / "walk";
  auto r = run_killed_writing("trial_001.json", walk(out));
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  EXPECT_EQ(trials_kept(out), 1);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  r = run_killed_writing("summary.json", walk(out), "--resume");
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 of 2 trials kept by the killed run, 1 run now"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  r = run(walk(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("2 of 2 trials kept by the killed run, 0 run now"));
  EXPECT_EQ(testing::output_files(out), expected);
}

TEST_F(CliResume, TuneKilledThenResumedWritesTheSameChoice) {
  const auto tune = [&](const fs::path& out) {
    return std::vector<std::string>{"tune",
                                    "--cycle",
                                    cycle_.string(),
                                    "--policy",
                                    "hand-tuned",
                                    "--param",
                                    "a_roll=0,0.2,0.4",
                                    "--trials",
                                    "3",
                                    "--seed",
                                    "4001",
                                    "--course",
                                    "0.5",
                                    "--max-seconds",
                                    "1",
                                    "--threads",
                                    "2",
                                    "--out",
                                    out.string()};
  };
  ASSERT_EQ(run(tune(base_ / "reference")).status, 0);
  const auto expected = testing::output_files(base_ / "reference");
  ASSERT_EQ(expected.size(), 1u);  // tune.json
  // Killed in the second candidate's trials, the first candidate's three kept.
  const fs::path out = base_ / "tune";
  const auto killed = run_killed_writing("row_001_trial_001.json", tune(out));
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  EXPECT_GE(trials_kept(out), 3);
  EXPECT_FALSE(fs::exists(out / "tune.json"));
  const auto r = run(tune(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("trials kept by the killed run"));
  EXPECT_EQ(testing::output_files(out), expected);
}

TEST_F(CliResume, SensitivityKilledThenResumedWritesTheSameFilesAndRowsOnce) {
  const auto sweep = [&](const fs::path& out) {
    return testing::short_sensitivity_sweep(cycle_, db_, out);
  };

  ASSERT_EQ(run(sweep(base_ / "reference")).status, 0);
  const auto expected = testing::output_files(base_ / "reference");
  ASSERT_EQ(expected.size(), 3u);    // sensitivity.csv, .json, .png
  ASSERT_EQ(runs_in_history(), 2u);  // one row per cell

  // Killed in the second cell (2 cells, each 2 playbacks and 2 engine walks: 8 trials).
  const fs::path out = base_ / "sweep";
  const auto killed = run_killed_writing("cell_001_trial_000.json", sweep(out));
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  EXPECT_GE(trials_kept(out), 1);
  EXPECT_FALSE(fs::exists(out / "sensitivity.json"));
  // Resumed, and killed after its rows are recorded, marking the staged folder's journal
  // finished: the folder not yet in place.
  auto r = run_killed_writing("run.json", sweep(out), "--resume");
  ASSERT_EQ(r.status, 128 + SIGKILL) << r.err;
  EXPECT_FALSE(fs::exists(out / "sensitivity.json"));
  EXPECT_EQ(runs_in_history(), 4u);
  // Resumed again: nothing runs, the rows are not recorded twice, the reference's files.
  r = run(sweep(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("8 of 8 trials kept by the killed run, 0 run now"));
  EXPECT_EQ(runs_in_history(), 4u);
  EXPECT_EQ(testing::output_files(out), expected);
  r = run(sweep(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("nothing to resume"));
  EXPECT_EQ(runs_in_history(), 4u);
}

// regress.json without what differs between two uninterrupted runs: the run's time, label and
// ids, the cells' wall times, the baselines' names (their run ids).
nlohmann::json without_run_stamps(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* key :
         {"regress_run", "label", "run_time", "wall_time_s", "run_id", "source"}) {
      j.erase(key);
    }
    for (auto& [key, value] : j.items()) value = without_run_stamps(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = without_run_stamps(value);
  }
  return j;
}

TEST_F(CliResume, RegressKilledThenResumedRecordsEachCellOnceAgainstTheSameBaseline) {
  // A cycle leaning forward falls within a second: two cells of three short trials.
  testing::save_tipping_matrix(base_);
  const auto regress = [&](const fs::path& out) {
    return std::vector<std::string>{"regress", "--scenarios", (base_ / "nightly.yaml").string(),
                                    "--db",    db_.string(),  "--threads",
                                    "2",       "--out",       out.string()};
  };
  ASSERT_EQ(run(regress(base_ / "first")).status, 0);
  const auto second = run(regress(base_ / "second"));  // against the first: "~"
  ASSERT_EQ(second.status, 0) << second.err;
  ASSERT_EQ(runs_in_history(), 4u);

  // Killed in cell b's trials, after cell a's row is recorded.
  const fs::path out = base_ / "killed";
  const auto killed = run_killed_writing("cell_001_trial_001.json", regress(out));
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  EXPECT_EQ(runs_in_history(), 5u);
  // Resumed: cell b's missing trials run, each cell once in the history, compared with the
  // second run (not with its own cell a), as the second was compared with the first.
  auto r = run(regress(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("trials kept by the killed run"));
  EXPECT_EQ(runs_in_history(), 6u);
  const auto resumed = nlohmann::json::parse(testing::read_file(out / "regress.json"));
  EXPECT_EQ(without_run_stamps(resumed),
            without_run_stamps(
                nlohmann::json::parse(testing::read_file(base_ / "second" / "regress.json"))));
  EXPECT_EQ(resumed["summary"]["no_change"], 2);
  const auto second_json =
      nlohmann::json::parse(testing::read_file(base_ / "second" / "regress.json"));
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(resumed["cells"][i]["baseline"]["run_id"], second_json["cells"][i]["run_id"]) << i;
  }
  r = run(regress(out), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("nothing to resume"));
  EXPECT_EQ(runs_in_history(), 6u);
}

// Two `evaluate` processes, 20 runs each, into one fresh history at the same time.
TEST(CliHistory, TwoEvaluateProcessesAppendingToOneHistoryLoseNothing) {
  const fs::path base = testing::temp_dir("cli-two-writers");
  const fs::path cycle = testing::save_stepping_cycle(base);
  const fs::path db = base / "gaitcoach.db";
  constexpr int kRuns = 20;
  std::vector<pid_t> writers;
  for (const std::string w : {"A", "B"}) {
    // A shell loop of runs, stopping at the first that fails (its message in the log).
    const std::string loop = "for i in $(seq 1 " + std::to_string(kRuns) + "); do " +
                             q(GAITCOACH_BINARY) + " evaluate --cycle " + q(cycle) +
                             " --trials 1 --course 0.5 --max-seconds 0.2 --record none --threads 1"
                             " --db " +
                             q(db) + " --scenario writer-" + w + " --cell " + w + "-$i --out " +
                             q(base / w) + "-$i >/dev/null || exit 1; done";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int fd = ::open((base / (w + ".log")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) ::dup2(fd, STDERR_FILENO);
      ::execl("/bin/sh", "sh", "-c", loop.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    writers.push_back(pid);
  }
  for (std::size_t i = 0; i < writers.size(); ++i) {
    int status = 0;
    ASSERT_EQ(waitpid(writers[i], &status, 0), writers[i]);
    const std::string log = testing::read_file(base / (i == 0 ? "A.log" : "B.log"));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
    EXPECT_THAT(log, ::testing::Not(HasSubstr("locked"))) << log;
  }
  const History history = History::open(db);
  EXPECT_EQ(history.runs().size(), 2u * kRuns);
  for (const std::string w : {"A", "B"}) {
    EXPECT_EQ(history.runs({.scenario = "writer-" + w, .cell = ""}).size(),
              static_cast<std::size_t>(kRuns));
    for (int i = 1; i <= kRuns; ++i) {
      const auto cell = history.runs({.scenario = "", .cell = w + "-" + std::to_string(i)});
      ASSERT_EQ(cell.size(), 1u) << w << "-" << i;
      EXPECT_EQ(cell.front().trials, 1);
    }
  }
  EXPECT_EQ(history.integrity_check(), "ok");
}

}  // namespace
}  // namespace gaitcoach
