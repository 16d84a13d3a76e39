#include "reports/history.hpp"

#include <sqlite3.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <iterator>
#include <regex>
#include <stdexcept>
#include <utility>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports {
namespace {

std::string quoted(const std::filesystem::path& path) {
  return "'" + path.string() + "'";
}

// A damaged or foreign file, or one that cannot be opened, is the user's input being wrong;
// anything else SQLite reports is an operational failure.
[[noreturn]] void fail(const std::filesystem::path& path, int rc, const std::string& message,
                       const std::string& doing) {
  const int primary = rc & 0xff;
  if (primary == SQLITE_NOTADB) {
    throw InputError("history file " + quoted(path) + " is not a SQLite database (" + message +
                     ")");
  }
  if (primary == SQLITE_CORRUPT) {
    throw InputError("history file " + quoted(path) + " is damaged (" + message + ")");
  }
  if (primary == SQLITE_CANTOPEN) {
    throw InputError("cannot open history file " + quoted(path) + " (" + message + ")");
  }
  throw std::runtime_error("history file " + quoted(path) + ": " + doing + " failed: " + message);
}

[[noreturn]] void fail(const std::filesystem::path& path, sqlite3* db, int rc,
                       const std::string& doing) {
  fail(path, rc, db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc), doing);
}

void exec(const std::filesystem::path& path, sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    const std::string message = error != nullptr ? error : sqlite3_errstr(rc);
    sqlite3_free(error);
    fail(path, rc, message, sql);
  }
}

class Statement {
 public:
  Statement(const std::filesystem::path& path, sqlite3* db, const char* sql)
      : path_(path), db_(db), sql_(sql) {
    const int rc = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) fail(path_, db_, rc, sql_);
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() { sqlite3_finalize(stmt_); }

  Statement& bind(int index, std::int64_t value) {
    check(sqlite3_bind_int64(stmt_, index, value));
    return *this;
  }
  Statement& bind(int index, double value) {
    check(sqlite3_bind_double(stmt_, index, value));
    return *this;
  }
  Statement& bind_null(int index) {
    check(sqlite3_bind_null(stmt_, index));
    return *this;
  }
  Statement& bind(int index, const std::string& value) {
    check(sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()),
                            SQLITE_TRANSIENT));
    return *this;
  }

  // True while there is a row to read.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(path_, db_, rc, sql_);
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  bool is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  std::int64_t int64(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string text(int column) const {
    const auto* p = sqlite3_column_text(stmt_, column);
    return p != nullptr ? reinterpret_cast<const char*>(p) : "";
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail(path_, db_, rc, std::string("binding a value of ") + sql_);
  }

  const std::filesystem::path& path_;
  sqlite3* db_;
  const char* sql_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE takes the write lock up front, so a second writer waits in the busy handler
// instead of failing half-way through with a lock upgrade it cannot get. SQLite may still answer
// SQLITE_BUSY without asking the handler (another connection recovering the WAL index, a
// deadlock it foresees); BEGIN is then tried again, every millisecond up to the busy timeout.
class WriteTransaction {
 public:
  WriteTransaction(const std::filesystem::path& path, sqlite3* db) : path_(path), db_(db) {
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(History::kBusyTimeoutMs);
    for (;;) {
      const int rc = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
      if (rc == SQLITE_OK) return;
      if ((rc & 0xff) != SQLITE_BUSY || std::chrono::steady_clock::now() >= give_up) {
        fail(path_, db_, rc, "BEGIN IMMEDIATE (waiting for the write lock)");
      }
      sqlite3_sleep(1);
    }
  }
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  ~WriteTransaction() {
    if (!committed_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    exec(path_, db_, "COMMIT");
    committed_ = true;
  }

 private:
  const std::filesystem::path& path_;
  sqlite3* db_;
  bool committed_ = false;
};

int user_version(const std::filesystem::path& path, sqlite3* db) {
  Statement s(path, db, "PRAGMA user_version");
  s.step();
  return static_cast<int>(s.int64(0));
}

// Migrations: element v brings the schema from version v to v + 1.
constexpr const char* kMigrations[] = {
    R"sql(
CREATE TABLE runs (
  run_id INTEGER PRIMARY KEY AUTOINCREMENT,
  run_time TEXT NOT NULL,
  git_commit TEXT NOT NULL,
  config_hash TEXT NOT NULL,
  scenario TEXT NOT NULL,
  cell TEXT NOT NULL,
  policy TEXT NOT NULL,
  engine TEXT NOT NULL,
  trained_on TEXT NOT NULL,
  cycle TEXT NOT NULL,
  course_cm REAL NOT NULL,
  seed INTEGER NOT NULL,
  uncertainty TEXT NOT NULL
);
CREATE INDEX runs_by_cell ON runs (cell, run_id);
CREATE INDEX runs_by_scenario ON runs (scenario, run_id);
CREATE TABLE trials (
  run_id INTEGER NOT NULL REFERENCES runs (run_id) ON DELETE CASCADE,
  trial_index INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  distance_cm REAL NOT NULL,
  fell INTEGER NOT NULL CHECK (fell IN (0, 1)),
  time_s REAL NOT NULL,
  fall_direction TEXT NOT NULL,
  PRIMARY KEY (run_id, trial_index)
) WITHOUT ROWID;
CREATE TABLE baselines (
  cell TEXT PRIMARY KEY,
  run_id INTEGER NOT NULL UNIQUE REFERENCES runs (run_id) ON DELETE CASCADE
);
)sql",
    R"sql(
ALTER TABLE runs ADD COLUMN run_key TEXT;
CREATE UNIQUE INDEX runs_by_key ON runs (run_key) WHERE run_key IS NOT NULL;
)sql",
};
static_assert(std::size(kMigrations) == History::kSchemaVersion);

void migrate(const std::filesystem::path& path, sqlite3* db) {
  WriteTransaction transaction(path, db);
  // Another process may have migrated between our first look and taking the write lock.
  const int version = user_version(path, db);
  if (version > History::kSchemaVersion) {
    throw InputError("history file " + quoted(path) + " has schema version " +
                     std::to_string(version) + ", newer than version " +
                     std::to_string(History::kSchemaVersion) +
                     " that this gaitcoach knows; use a newer gaitcoach");
  }
  if (version == History::kSchemaVersion) return;
  if (version == 0) {
    Statement s(path, db, "SELECT count(*) FROM sqlite_schema");
    s.step();
    if (s.int64(0) != 0) {
      throw InputError("history file " + quoted(path) +
                       " is a SQLite database with tables but no gaitcoach schema version; it "
                       "is not a gaitcoach results history");
    }
  }
  for (int v = version; v < History::kSchemaVersion; ++v) exec(path, db, kMigrations[v]);
  exec(path, db, "PRAGMA user_version = " + std::to_string(History::kSchemaVersion));
  transaction.commit();
}

// Changing the journal mode needs an exclusive lock for a moment; when several processes open
// a fresh file at once, the losers retry until the busy timeout.
void enable_wal(const std::filesystem::path& path, sqlite3* db) {
  constexpr int kRetryMs = 10;
  for (int waited_ms = 0;; waited_ms += kRetryMs) {
    sqlite3_stmt* stmt = nullptr;
    int rc = sqlite3_prepare_v2(db, "PRAGMA journal_mode = WAL", -1, &stmt, nullptr);
    std::string mode;
    if (rc == SQLITE_OK) {
      rc = sqlite3_step(stmt);
      if (rc == SQLITE_ROW) {
        const auto* p = sqlite3_column_text(stmt, 0);
        mode = p != nullptr ? reinterpret_cast<const char*>(p) : "";
        rc = SQLITE_OK;
      }
    }
    sqlite3_finalize(stmt);
    if (rc == SQLITE_OK) {
      if (mode != "wal") {
        throw std::runtime_error("history file " + quoted(path) +
                                 " cannot use the WAL journal (journal mode stays '" + mode +
                                 "'); is it on a network file system?");
      }
      return;
    }
    if ((rc & 0xff) != SQLITE_BUSY || waited_ms >= History::kBusyTimeoutMs) {
      fail(path, db, rc, "switching to the WAL journal");
    }
    sqlite3_sleep(kRetryMs);
  }
}

// SQLite's own timeout handler backs off to 100 ms sleeps; a writer that polls that rarely
// almost never catches the short gap between another process's back-to-back transactions.
// Polling every millisecond keeps waiting writers in the race until the timeout.
int retry_every_millisecond(void*, int attempts) {
  if (attempts >= History::kBusyTimeoutMs) return 0;
  sqlite3_sleep(1);
  return 1;
}

void check_run_info(const RunInfo& info) {
  if (info.cell.empty()) throw InputError("a run recorded in the history needs a cell name");
  static const std::regex iso8601(
      R"(\d{4}-(0[1-9]|1[0-2])-(0[1-9]|[12]\d|3[01]))"
      R"((T([01]\d|2[0-3]):[0-5]\d(:([0-5]\d|60)(\.\d+)?)?(Z|[+-]([01]\d|2[0-3])(:?[0-5]\d)?)?)?)");
  if (!std::regex_match(info.run_time, iso8601)) {
    throw InputError("run time '" + info.run_time +
                     "' is not an ISO-8601 date-time such as 2024-05-01T02:00:00Z");
  }
}

void check_evaluation(const Evaluation& e) {
  if (!std::isfinite(e.course_cm)) {
    throw InputError("the evaluation's course_cm is not a finite number");
  }
  for (std::size_t i = 0; i < e.trials.size(); ++i) {
    const TrialResult& t = e.trials[i];
    const char* bad = !std::isfinite(t.distance_cm) ? "distance_cm"
                      : !std::isfinite(t.time_s)    ? "time_s"
                                                    : nullptr;
    if (bad != nullptr) {
      throw InputError("trial " + std::to_string(i) + " of the evaluation has a non-finite " + bad +
                       "; the history stores only finite numbers");
    }
  }
}

// SQLite integers are signed; seeds keep their 64 bits by reinterpretation.
std::int64_t to_column(std::uint64_t seed) {
  return std::bit_cast<std::int64_t>(seed);
}
std::uint64_t seed_from_column(std::int64_t v) {
  return std::bit_cast<std::uint64_t>(v);
}

constexpr const char* kSelectRuns = R"sql(
SELECT r.run_id, r.run_time, r.git_commit, r.config_hash, r.scenario, r.cell, r.policy, r.engine,
       r.trained_on, r.cycle, r.course_cm, r.seed, r.uncertainty,
       (SELECT count(*) FROM trials t WHERE t.run_id = r.run_id),
       (SELECT count(*) FROM trials t WHERE t.run_id = r.run_id AND t.fell = 0),
       EXISTS (SELECT 1 FROM baselines b WHERE b.run_id = r.run_id)
FROM runs r
)sql";

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.run_id = s.int64(0);
  r.info.run_time = s.text(1);
  r.info.git_commit = s.text(2);
  r.info.config_hash = s.text(3);
  r.info.scenario = s.text(4);
  r.info.cell = s.text(5);
  r.policy = s.text(6);
  r.engine = s.text(7);
  r.trained_on = s.text(8);
  r.cycle = s.text(9);
  r.course_cm = s.real(10);
  r.seed = seed_from_column(s.int64(11));
  r.uncertainty = s.text(12);
  r.trials = static_cast<int>(s.int64(13));
  r.finished = static_cast<int>(s.int64(14));
  r.baseline = s.int64(15) != 0;
  return r;
}

std::vector<RunRecord> query_runs(const std::filesystem::path& path, sqlite3* db,
                                  const std::string& where_and_order,
                                  const std::vector<std::string>& text_args,
                                  std::optional<std::int64_t> id_arg = std::nullopt) {
  const std::string sql = std::string(kSelectRuns) + where_and_order;
  Statement s(path, db, sql.c_str());
  int index = 1;
  for (const auto& a : text_args) s.bind(index++, a);
  if (id_arg) s.bind(index++, *id_arg);
  std::vector<RunRecord> runs;
  while (s.step()) runs.push_back(read_run(s));
  return runs;
}

std::optional<RunRecord> first(std::vector<RunRecord> runs) {
  if (runs.empty()) return std::nullopt;
  return std::move(runs.front());
}

}  // namespace

History History::open(const std::filesystem::path& path) {
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close_v2(db);
    fail(path, rc, message, "opening");
  }
  History history(path, db);  // owns db from here on, also when a check below throws
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_handler(db, retry_every_millisecond, nullptr);
  exec(path, db, "PRAGMA foreign_keys = ON");
  // The first read of the header tells a foreign file apart before anything is written.
  const int version = user_version(path, db);
  if (version > kSchemaVersion) {
    throw InputError("history file " + quoted(path) + " has schema version " +
                     std::to_string(version) + ", newer than version " +
                     std::to_string(kSchemaVersion) +
                     " that this gaitcoach knows; use a newer gaitcoach");
  }
  enable_wal(path, db);
  if (version < kSchemaVersion) migrate(path, db);
  return history;
}

History::History(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}

History::History(History&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

History& History::operator=(History&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    path_ = std::move(other.path_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

History::~History() {
  sqlite3_close_v2(db_);
}

std::int64_t History::record(const Evaluation& evaluation, const RunInfo& info) {
  check_run_info(info);
  check_evaluation(evaluation);
  WriteTransaction transaction(path_, db_);
  if (!info.run_key.empty()) {
    Statement known(path_, db_, "SELECT run_id FROM runs WHERE run_key = ?1");
    known.bind(1, info.run_key);
    if (known.step()) return known.int64(0);  // the transaction rolls back: nothing written
  }
  Statement run(path_, db_, R"sql(
INSERT INTO runs (run_time, git_commit, config_hash, scenario, cell, policy, engine, trained_on,
                  cycle, course_cm, seed, uncertainty, run_key)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)
)sql");
  run.bind(1, info.run_time)
      .bind(2, info.git_commit)
      .bind(3, info.config_hash)
      .bind(4, info.scenario)
      .bind(5, info.cell)
      .bind(6, evaluation.policy)
      .bind(7, evaluation.engine)
      .bind(8, evaluation.trained_on)
      .bind(9, evaluation.cycle)
      .bind(10, evaluation.course_cm)
      .bind(11, to_column(evaluation.seed))
      .bind(12, evaluation.uncertainty);
  if (info.run_key.empty()) {
    run.bind_null(13);
  } else {
    run.bind(13, info.run_key);
  }
  run.step();
  const std::int64_t run_id = sqlite3_last_insert_rowid(db_);

  Statement trial(path_, db_, R"sql(
INSERT INTO trials (run_id, trial_index, seed, distance_cm, fell, time_s, fall_direction)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)
)sql");
  for (std::size_t i = 0; i < evaluation.trials.size(); ++i) {
    const TrialResult& t = evaluation.trials[i];
    trial.bind(1, run_id)
        .bind(2, static_cast<std::int64_t>(i))
        .bind(3, to_column(t.seed))
        .bind(4, t.distance_cm)
        .bind(5, std::int64_t{t.fell ? 1 : 0})
        .bind(6, t.time_s)
        .bind(7, to_string(t.fall_direction));
    trial.step();
    trial.reset();
  }
  transaction.commit();
  return run_id;
}

std::vector<RunRecord> History::runs(const RunFilter& filter) const {
  return query_runs(path_, db_,
                    "WHERE (?1 = '' OR r.scenario = ?1) AND (?2 = '' OR r.cell = ?2) "
                    "ORDER BY r.run_id",
                    {filter.scenario, filter.cell});
}

std::optional<RunRecord> History::run(std::int64_t run_id) const {
  return first(query_runs(path_, db_, "WHERE r.run_id = ?1", {}, run_id));
}

Evaluation History::load(std::int64_t run_id) const {
  const std::optional<RunRecord> r = run(run_id);
  if (!r) {
    throw InputError("history file " + quoted(path_) + " has no run with id " +
                     std::to_string(run_id));
  }
  Evaluation e;
  e.policy = r->policy;
  e.engine = r->engine;
  e.trained_on = r->trained_on;
  e.cycle = r->cycle;
  e.course_cm = r->course_cm;
  e.seed = r->seed;
  e.uncertainty = r->uncertainty;
  Statement s(path_, db_, R"sql(
SELECT seed, distance_cm, fell, time_s, fall_direction FROM trials WHERE run_id = ?1
ORDER BY trial_index
)sql");
  s.bind(1, run_id);
  while (s.step()) {
    TrialResult t;
    t.seed = seed_from_column(s.int64(0));
    t.distance_cm = s.real(1);
    t.fell = s.int64(2) != 0;
    t.time_s = s.real(3);
    try {
      t.fall_direction = fall_direction_from_string(s.text(4));
    } catch (const InputError& error) {
      throw InputError("history file " + quoted(path_) + ", run " + std::to_string(run_id) + ": " +
                       error.what());
    }
    e.trials.push_back(t);
  }
  return e;
}

std::optional<RunRecord> History::latest(const std::string& cell) const {
  return first(query_runs(path_, db_, "WHERE r.cell = ?1 ORDER BY r.run_id DESC LIMIT 1", {cell}));
}

void History::mark_baseline(std::int64_t run_id) {
  WriteTransaction transaction(path_, db_);
  // REPLACE drops the cell's previous baseline row (the conflict on the cell key).
  Statement s(path_, db_,
              "INSERT OR REPLACE INTO baselines (cell, run_id) "
              "SELECT cell, run_id FROM runs WHERE run_id = ?1");
  s.bind(1, run_id);
  s.step();
  if (sqlite3_changes(db_) == 0) {
    throw InputError("cannot mark run " + std::to_string(run_id) + " as baseline: history file " +
                     quoted(path_) + " has no such run");
  }
  transaction.commit();
}

void History::unmark_baseline(std::int64_t run_id) {
  WriteTransaction transaction(path_, db_);
  Statement s(path_, db_, "DELETE FROM baselines WHERE run_id = ?1");
  s.bind(1, run_id);
  s.step();
  transaction.commit();
}

std::optional<RunRecord> History::baseline(const std::string& cell) const {
  return first(query_runs(
      path_, db_, "WHERE r.run_id = (SELECT b.run_id FROM baselines b WHERE b.cell = ?1)", {cell}));
}

std::vector<TrendPoint> History::trend(const std::string& cell) const {
  Statement s(path_, db_, R"sql(
SELECT r.run_id, r.run_time, r.git_commit, t.distance_cm, t.fell
FROM runs r LEFT JOIN trials t ON t.run_id = r.run_id
WHERE r.cell = ?1
ORDER BY r.run_id, t.trial_index
)sql");
  s.bind(1, cell);
  std::vector<TrendPoint> points;
  std::vector<Evaluation> evaluations;
  while (s.step()) {
    const std::int64_t run_id = s.int64(0);
    if (points.empty() || points.back().run_id != run_id) {
      TrendPoint p;
      p.run_id = run_id;
      p.run_time = s.text(1);
      p.git_commit = s.text(2);
      points.push_back(p);
      evaluations.emplace_back();
    }
    if (s.is_null(3)) continue;  // a run without trials
    TrialResult t;
    t.distance_cm = s.real(3);
    t.fell = s.int64(4) != 0;
    evaluations.back().trials.push_back(t);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const DistanceSummary summary = summarize(evaluations[i]);
    points[i].trials = summary.trials;
    points[i].median_cm = summary.median_cm;
    points[i].finish_rate =
        summary.trials > 0 ? static_cast<double>(summary.finished) / summary.trials : 0.0;
  }
  return points;
}

int History::schema_version() const {
  return user_version(path_, db_);
}

std::string History::integrity_check() const {
  Statement s(path_, db_, "PRAGMA integrity_check");
  std::string findings;
  while (s.step()) {
    if (!findings.empty()) findings += "\n";
    findings += s.text(0);
  }
  return findings;
}

}  // namespace gaitcoach::reports
