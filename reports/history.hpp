#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reports/results.hpp"
#include "reports/uses.hpp"

struct sqlite3;

namespace gaitcoach::reports {

// Where and from what an evaluation came. The caller supplies the time: nothing in the history
// reads the clock, so the same inputs give the same file.
struct RunInfo {
  std::string run_time;     // ISO-8601, e.g. "2024-05-01T02:00:00Z"; date-only also accepted
  std::string git_commit;   // commit of the binary that produced the evaluation
  std::string config_hash;  // hash of the configuration it ran with
  std::string scenario;     // free-form label, e.g. "nightly"
  std::string cell;         // which cell of the evaluation matrix; must not be empty
  // The run's own key (a resumable run's journal, robot/io/run_journal.hpp), or empty: a run
  // recorded again under a key the history holds is not recorded twice.
  std::string run_key;
};

// One stored run without its trials.
struct RunRecord {
  std::int64_t run_id = 0;
  RunInfo info;
  std::string policy;
  std::string engine;
  std::string trained_on;
  std::string cycle;
  double course_cm = 0.0;
  std::uint64_t seed = 0;
  std::string uncertainty;
  int trials = 0;
  int finished = 0;
  bool baseline = false;  // the baseline of its cell
};

struct RunFilter {
  std::string scenario;  // empty: any
  std::string cell;      // empty: any
};

// One point of a cell's trend over time.
struct TrendPoint {
  std::int64_t run_id = 0;
  std::string run_time;
  std::string git_commit;
  int trials = 0;
  double median_cm = 0.0;    // as in summarize()
  double finish_rate = 0.0;  // finished / trials, 0 without trials
};

// The results history: every evaluation ever recorded, in one SQLite file. Appending is safe
// from several processes at once: the WAL journal, and every write in a BEGIN IMMEDIATE
// transaction that waits for the write lock up to 10 s (polled every millisecond, BEGIN retried
// when SQLite reports the file busy without waiting). One History holds one connection; use one
// History per thread.
//
// Errors: a file that is not a SQLite database, is corrupt, cannot be opened, or holds a newer
// schema throws InputError naming the file; other SQLite failures (e.g. still locked after the
// busy timeout, disk full) throw std::runtime_error naming the file.
class History {
 public:
  static constexpr int kSchemaVersion = 2;
  static constexpr int kBusyTimeoutMs = 10000;

  // Opens or creates the file and brings an older schema (version 0: empty file) up to date.
  static History open(const std::filesystem::path& path);

  History(History&& other) noexcept;
  History& operator=(History&& other) noexcept;
  History(const History&) = delete;
  History& operator=(const History&) = delete;
  ~History();

  // Appends the evaluation and its trials in one transaction; returns the new run id, or, when
  // info.run_key is that of a run already recorded, writes nothing and returns that run's id.
  // Throws InputError (and writes nothing) on an empty cell, a run time that is not ISO-8601,
  // or a non-finite number in the evaluation.
  std::int64_t record(const Evaluation& evaluation, const RunInfo& info);

  // Runs in recording order (ascending run id).
  std::vector<RunRecord> runs(const RunFilter& filter = {}) const;
  std::optional<RunRecord> run(std::int64_t run_id) const;
  Evaluation load(std::int64_t run_id) const;  // InputError when there is no such run
  std::optional<RunRecord> latest(const std::string& cell) const;  // highest run id of the cell

  // A cell has at most one baseline: marking a run replaces its cell's previous baseline.
  void mark_baseline(std::int64_t run_id);    // InputError when there is no such run
  void unmark_baseline(std::int64_t run_id);  // no-op when the run is not a baseline
  std::optional<RunRecord> baseline(const std::string& cell) const;

  // The cell's runs in recording order, for trend figures.
  std::vector<TrendPoint> trend(const std::string& cell) const;

  int schema_version() const;
  std::string integrity_check() const;  // "ok", or SQLite's findings one per line
  const std::filesystem::path& path() const { return path_; }

 private:
  History(std::filesystem::path path, sqlite3* db);

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace gaitcoach::reports
