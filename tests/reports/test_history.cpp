#include "reports/history.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <string>
#include <thread>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;

Evaluation seeded_evaluation(std::uint64_t seed, int trials, int finished) {
  Evaluation e;
  e.policy = "closed-loop";
  e.engine = "zmp";
  e.trained_on = "sine";
  e.cycle = "cycles/zmp-advised";
  e.course_cm = 1130.0;
  e.seed = seed;
  e.uncertainty = "default";
  for (int i = 0; i < trials; ++i) {
    TrialResult t;
    t.seed = seed * 1000 + static_cast<std::uint64_t>(i);
    t.fell = i >= finished;
    t.distance_cm = t.fell ? 100.0 * (i + 1) : 1130.0;
    t.time_s = t.fell ? 5.0 * (i + 1) : 120.0;
    t.fall_direction = t.fell ? FallDirection::kBackward : FallDirection::kNone;
    e.trials.push_back(t);
  }
  return e;
}

RunInfo info(const std::string& cell, const std::string& time = "2024-05-01T02:00:00Z",
             const std::string& scenario = "nightly") {
  return {.run_time = time,
          .git_commit = "0123456789ab",
          .config_hash = "cfg-42",
          .scenario = scenario,
          .cell = cell,
          .run_key = ""};
}

// Reads a PRAGMA through a connection of its own, the way any other SQLite client would.
std::string raw_pragma(const std::filesystem::path& path, const std::string& pragma) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, ("PRAGMA " + pragma).c_str(), -1, &stmt, nullptr), SQLITE_OK);
  std::string value;
  if (sqlite3_step(stmt) == SQLITE_ROW) {
    value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

void raw_exec(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(History, EvaluationRoundTrips) {
  const auto file = testing::temp_dir("history-roundtrip") / "history.db";
  Evaluation e = seeded_evaluation(std::numeric_limits<std::uint64_t>::max(), 4, 1);
  e.trials[2].fall_direction = FallDirection::kLeft;
  e.trials[2].distance_cm = 312.625;
  std::int64_t id = 0;
  {
    History h = History::open(file);
    id = h.record(e, info("zmp/closed-loop/default"));
  }
  const History h = History::open(file);
  const Evaluation back = h.load(id);
  EXPECT_EQ(back.policy, e.policy);
  EXPECT_EQ(back.engine, e.engine);
  EXPECT_EQ(back.trained_on, e.trained_on);
  EXPECT_EQ(back.cycle, e.cycle);
  EXPECT_EQ(back.course_cm, e.course_cm);
  EXPECT_EQ(back.seed, e.seed);
  EXPECT_EQ(back.uncertainty, e.uncertainty);
  ASSERT_EQ(back.trials.size(), e.trials.size());
  for (std::size_t i = 0; i < e.trials.size(); ++i) {
    EXPECT_EQ(back.trials[i].seed, e.trials[i].seed);
    EXPECT_EQ(back.trials[i].distance_cm, e.trials[i].distance_cm);
    EXPECT_EQ(back.trials[i].fell, e.trials[i].fell);
    EXPECT_EQ(back.trials[i].time_s, e.trials[i].time_s);
    EXPECT_EQ(back.trials[i].fall_direction, e.trials[i].fall_direction);
  }
  const auto run = h.run(id);
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->info.run_time, "2024-05-01T02:00:00Z");
  EXPECT_EQ(run->info.git_commit, "0123456789ab");
  EXPECT_EQ(run->info.config_hash, "cfg-42");
  EXPECT_EQ(run->info.scenario, "nightly");
  EXPECT_EQ(run->info.cell, "zmp/closed-loop/default");
  EXPECT_EQ(run->trials, 4);
  EXPECT_EQ(run->finished, 1);
  EXPECT_FALSE(run->baseline);
  EXPECT_THAT([&] { h.load(id + 1); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no run with id")));
}

TEST(History, SchemaVersionAndWalJournalAreSet) {
  const auto file = testing::temp_dir("history-schema") / "history.db";
  {
    const History h = History::open(file);
    EXPECT_EQ(h.schema_version(), History::kSchemaVersion);
  }
  EXPECT_EQ(raw_pragma(file, "user_version"), std::to_string(History::kSchemaVersion));
  EXPECT_EQ(raw_pragma(file, "journal_mode"), "wal");
  // Opening again leaves an up-to-date file as it is.
  EXPECT_EQ(History::open(file).schema_version(), History::kSchemaVersion);
}

TEST(History, EmptyFileIsMigratedFromVersionZero) {
  const auto file = testing::temp_dir("history-empty") / "history.db";
  std::ofstream(file).close();
  History h = History::open(file);
  EXPECT_EQ(h.schema_version(), History::kSchemaVersion);
  EXPECT_GT(h.record(seeded_evaluation(1, 2, 1), info("c")), 0);
}

TEST(History, VersionOneFileIsUpgradedKeepingItsRuns) {
  const auto file = testing::temp_dir("history-v1") / "history.db";
  // The schema as version 1 shipped it, with one run of two trials.
  raw_exec(file, R"sql(
CREATE TABLE runs (run_id INTEGER PRIMARY KEY AUTOINCREMENT, run_time TEXT NOT NULL,
  git_commit TEXT NOT NULL, config_hash TEXT NOT NULL, scenario TEXT NOT NULL, cell TEXT NOT NULL,
  policy TEXT NOT NULL, engine TEXT NOT NULL, trained_on TEXT NOT NULL, cycle TEXT NOT NULL,
  course_cm REAL NOT NULL, seed INTEGER NOT NULL, uncertainty TEXT NOT NULL);
CREATE INDEX runs_by_cell ON runs (cell, run_id);
CREATE INDEX runs_by_scenario ON runs (scenario, run_id);
CREATE TABLE trials (run_id INTEGER NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  trial_index INTEGER NOT NULL, seed INTEGER NOT NULL, distance_cm REAL NOT NULL,
  fell INTEGER NOT NULL CHECK (fell IN (0, 1)), time_s REAL NOT NULL,
  fall_direction TEXT NOT NULL, PRIMARY KEY (run_id, trial_index)) WITHOUT ROWID;
CREATE TABLE baselines (cell TEXT PRIMARY KEY,
  run_id INTEGER NOT NULL UNIQUE REFERENCES runs (run_id) ON DELETE CASCADE);
INSERT INTO runs VALUES (1, '2024-05-01', 'abc', 'cfg', 'nightly', 'old', 'open-loop', 'zmp', '',
  'cycles/zmp', 1130.0, 1, 'default');
INSERT INTO trials VALUES (1, 0, 1, 100.0, 1, 5.0, 'forward'), (1, 1, 2, 1130.0, 0, 60.0, 'none');
PRAGMA user_version = 1;
)sql");
  History h = History::open(file);
  EXPECT_EQ(h.schema_version(), History::kSchemaVersion);
  ASSERT_EQ(h.runs().size(), 1u);
  EXPECT_EQ(h.runs()[0].info.cell, "old");
  EXPECT_EQ(h.runs()[0].trials, 2);
  EXPECT_EQ(h.record(seeded_evaluation(1, 2, 1), info("new")), 2);
  EXPECT_EQ(h.integrity_check(), "ok");
}

TEST(History, RunRecordedAgainUnderItsKeyIsKeptOnce) {
  const auto file = testing::temp_dir("history-key") / "history.db";
  History h = History::open(file);
  RunInfo keyed = info("cell");
  keyed.run_key = "0f1e2d3c";
  const std::int64_t first = h.record(seeded_evaluation(1, 3, 1), keyed);
  EXPECT_EQ(h.record(seeded_evaluation(1, 3, 1), info("cell")),
            first + 1);  // no key: a run of its own
  EXPECT_EQ(h.record(seeded_evaluation(1, 3, 1), keyed), first);
  EXPECT_EQ(h.runs().size(), 2u);
  keyed.run_key = "another";
  EXPECT_EQ(h.record(seeded_evaluation(1, 3, 1), keyed), first + 2);
  EXPECT_EQ(h.runs().size(), 3u);
}

TEST(History, NewerSchemaIsRefused) {
  const auto file = testing::temp_dir("history-newer") / "history.db";
  raw_exec(file, "PRAGMA user_version = 7");
  EXPECT_THAT([&] { History::open(file); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  HasSubstr(file.string()), HasSubstr("schema version 7"), HasSubstr("newer"))));
  EXPECT_EQ(raw_pragma(file, "user_version"), "7");
}

TEST(History, ForeignDatabaseIsRefused) {
  const auto file = testing::temp_dir("history-foreign") / "other.db";
  raw_exec(file, "CREATE TABLE photos (id INTEGER PRIMARY KEY)");
  EXPECT_THAT([&] { History::open(file); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr(file.string()), HasSubstr("not a gaitcoach"))));
}

TEST(History, GarbageFileIsAClearError) {
  const auto file = testing::temp_dir("history-garbage") / "history.db";
  {
    std::ofstream out(file);
    for (int i = 0; i < 200; ++i) out << "this is a results table, but not a database\n";
  }
  EXPECT_THAT([&] { History::open(file); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr(file.string()), HasSubstr("not a SQLite database"))));
  const auto missing_dir = file.parent_path() / "no-such-dir" / "history.db";
  EXPECT_THAT([&] { History::open(missing_dir); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(missing_dir.string())));
}

TEST(History, DamagedFileIsAClearError) {
  const auto file = testing::temp_dir("history-damaged") / "history.db";
  {
    History h = History::open(file);
    for (int i = 0; i < 40; ++i) h.record(seeded_evaluation(i, 10, 3), info("c"));
  }  // closing the last connection folds the WAL back into the file
  const auto size = std::filesystem::file_size(file);
  ASSERT_GT(size, 4u * 4096u);
  {
    std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(2 * 4096);
    for (std::uintmax_t i = 2 * 4096; i < size; ++i) io.put(static_cast<char>(0xA5));
  }
  const auto read_everything = [&] {
    const History h = History::open(file);
    for (const auto& r : h.runs()) h.load(r.run_id);
  };
  EXPECT_THAT(read_everything, ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                                   HasSubstr(file.string()), HasSubstr("damaged"))));
}

TEST(History, BadRecordsAreRefusedAndWriteNothing) {
  const auto file = testing::temp_dir("history-bad-record") / "history.db";
  History h = History::open(file);
  Evaluation nan = seeded_evaluation(1, 3, 1);
  nan.trials[1].distance_cm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { h.record(nan, info("c")); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("trial 1")));
  EXPECT_THROW(h.record(seeded_evaluation(1, 3, 1), info("")), InputError);
  EXPECT_THROW(h.record(seeded_evaluation(1, 3, 1), info("c", "yesterday")), InputError);
  EXPECT_THROW(h.record(seeded_evaluation(1, 3, 1), info("c", "2024-13-01T00:00:00Z")), InputError);
  EXPECT_TRUE(h.runs().empty());
  EXPECT_GT(h.record(seeded_evaluation(1, 3, 1), info("c", "2024-05-01T02:00:00.125+02:00")), 0);
  EXPECT_GT(h.record(seeded_evaluation(1, 3, 1), info("c", "2024-05-01")), 0);
}

TEST(History, ListsLatestBaselineAndTrend) {
  const auto file = testing::temp_dir("history-queries") / "history.db";
  History h = History::open(file);
  const auto a1 = h.record(seeded_evaluation(1, 4, 4), info("A", "2024-05-01T02:00:00Z"));
  const auto b1 = h.record(seeded_evaluation(2, 4, 0), info("B", "2024-05-01T02:10:00Z"));
  const auto a2 = h.record(seeded_evaluation(3, 4, 2), info("A", "2024-05-02T02:00:00Z"));
  const auto a3 = h.record(seeded_evaluation(4, 5, 1), info("A", "2024-05-03T02:00:00Z", "manual"));

  EXPECT_EQ(h.runs().size(), 4u);
  const auto nightly_a = h.runs({.scenario = "nightly", .cell = "A"});
  ASSERT_EQ(nightly_a.size(), 2u);
  EXPECT_EQ(nightly_a[0].run_id, a1);
  EXPECT_EQ(nightly_a[1].run_id, a2);
  EXPECT_EQ(h.runs({.scenario = "manual", .cell = ""}).size(), 1u);
  EXPECT_EQ(h.runs({.scenario = "", .cell = "B"}).at(0).run_id, b1);
  EXPECT_TRUE(h.runs({.scenario = "", .cell = "C"}).empty());

  EXPECT_EQ(h.latest("A")->run_id, a3);
  EXPECT_FALSE(h.latest("C").has_value());

  EXPECT_FALSE(h.baseline("A").has_value());
  h.mark_baseline(a1);
  h.mark_baseline(b1);
  EXPECT_EQ(h.baseline("A")->run_id, a1);
  EXPECT_TRUE(h.run(a1)->baseline);
  h.mark_baseline(a2);  // replaces a1 as the baseline of A
  EXPECT_EQ(h.baseline("A")->run_id, a2);
  EXPECT_FALSE(h.run(a1)->baseline);
  EXPECT_EQ(h.baseline("B")->run_id, b1);
  h.unmark_baseline(a2);
  EXPECT_FALSE(h.baseline("A").has_value());
  h.unmark_baseline(a2);
  EXPECT_EQ(h.baseline("B")->run_id, b1);
  EXPECT_THROW(h.mark_baseline(a3 + 100), InputError);

  const auto trend = h.trend("A");
  ASSERT_EQ(trend.size(), 3u);
  for (std::size_t i = 0; i < trend.size(); ++i) {
    const DistanceSummary s = summarize(h.load(trend[i].run_id));
    EXPECT_EQ(trend[i].trials, s.trials);
    EXPECT_DOUBLE_EQ(trend[i].median_cm, s.median_cm);
    EXPECT_DOUBLE_EQ(trend[i].finish_rate, static_cast<double>(s.finished) / s.trials);
  }
  EXPECT_EQ(trend[0].run_time, "2024-05-01T02:00:00Z");
  EXPECT_DOUBLE_EQ(trend[0].finish_rate, 1.0);
  EXPECT_DOUBLE_EQ(trend[1].finish_rate, 0.5);
  EXPECT_DOUBLE_EQ(trend[2].finish_rate, 0.2);
}

void append(const std::filesystem::path& file, int writer, int count) {
  History h = History::open(file);
  for (int i = 0; i < count; ++i) {
    h.record(seeded_evaluation(static_cast<std::uint64_t>(writer * 1000 + i), 5, 2),
             info("writer-" + std::to_string(writer)));
  }
}

void expect_all_present(const std::filesystem::path& file) {
  const History h = History::open(file);
  EXPECT_EQ(h.runs().size(), 100u);
  EXPECT_EQ(h.runs({.scenario = "", .cell = "writer-1"}).size(), 50u);
  EXPECT_EQ(h.runs({.scenario = "", .cell = "writer-2"}).size(), 50u);
  for (const auto& r : h.runs()) EXPECT_EQ(r.trials, 5);
  EXPECT_EQ(h.integrity_check(), "ok");
  EXPECT_EQ(raw_pragma(file, "integrity_check"), "ok");
}

TEST(History, TwoProcessesAppendingAtOnceLoseNothing) {
  const auto file = testing::temp_dir("history-processes") / "history.db";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int status = 0;
    try {
      append(file, 2, 50);
    } catch (...) {
      status = 1;
    }
    _exit(status);
  }
  append(file, 1, 50);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  expect_all_present(file);
}

TEST(History, TwoThreadsWithTheirOwnConnectionsLoseNothing) {
  const auto file = testing::temp_dir("history-threads") / "history.db";
  std::string errors[2];
  const auto writer = [&](int w) {
    try {
      append(file, w, 50);
    } catch (const std::exception& e) {
      errors[w - 1] = e.what();
    }
  };
  std::thread first(writer, 1);
  std::thread second(writer, 2);
  first.join();
  second.join();
  EXPECT_EQ(errors[0], "");
  EXPECT_EQ(errors[1], "");
  expect_all_present(file);
}

}  // namespace
}  // namespace gaitcoach
