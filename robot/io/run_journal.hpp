#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace gaitcoach::robot {

// What a long command keeps of its work while it runs, so that a killed run can be resumed
// (`--resume`): in OUT/.resume/, run.json (the command, its configuration, the run's key and
// start time) and one entry per finished piece of work, NAME.json, with any files the entry
// writes beside it (file(NAME.csv)) written before it. Every file is written atomically; an
// entry counts once its JSON is in place, so a run killed at any moment leaves whole entries or
// none. Entries are written from several threads at once.
class RunJournal {
 public:
  static constexpr const char* kFolder = ".resume";

  // Without `resume`: replaces any journal in `out` with an empty one. With it: reopens out's
  // journal, or starts an empty one when there is none. Throws InputError, one line naming the
  // folder, when out's journal is another command's, was made with another configuration (the
  // first setting that differs is named) or cannot be read; nothing is written then. `run_time`
  // is kept for a new journal; a reopened one keeps its own. Removes the temporary files killed
  // writers left in `out` and below it.
  RunJournal(const std::filesystem::path& out, const std::string& command,
             const nlohmann::json& config, const std::string& run_time, bool resume);
  // A new journal that ends neither finished nor with an entry (the run failed before its first
  // piece of work ended: bad input) is removed, and `out` with it when the journal made it.
  ~RunJournal();
  RunJournal(const RunJournal&) = delete;
  RunJournal& operator=(const RunJournal&) = delete;

  const std::filesystem::path& folder() const { return folder_; }  // OUT/.resume
  std::filesystem::path file(const std::string& name) const { return folder_ / name; }
  // A key unique to the run, the same when resumed (the results history records a key once).
  const std::string& run_key() const { return run_key_; }
  const std::string& run_time() const { return run_time_; }  // when the run was first started
  bool resumed() const { return resumed_; }                  // reopened with entries or finished

  // The entry NAME.json, when a run kept it; throws InputError naming the file when it is not
  // valid JSON.
  std::optional<nlohmann::json> entry(const std::string& name) const;
  void keep(const std::string& name, const nlohmann::json& entry);

  // Copies into this journal every entry of `other` (a journal of the same work, e.g. one
  // shard's, `--shard K/N`) that this one lacks, with the files beside it, each atomically and
  // every file before the entries, so a run killed while adopting leaves whole entries. Entries
  // named in `skip` (and their files, NAME.*) stay behind. Returns how many entries it copied.
  int adopt(const RunJournal& other, const std::vector<std::string>& skip = {});

  // Once the run's output is complete: what it became (e.g. the history's run id), kept in
  // run.json; the entries and their files are removed. A journal reopened after it is
  // finished() and keeps that outcome.
  void finish(const nlohmann::json& outcome);
  // finish() for an output folder staged beside `out` that replaces it whole (StagingDir): the
  // finished run.json is written into STAGED/.resume/, so that the journal is finished when, and
  // only when, the staged folder is in place; out's journal goes with the folder it replaces.
  void finish_staged(const std::filesystem::path& staged, const nlohmann::json& outcome);
  const std::optional<nlohmann::json>& finished() const { return outcome_; }

 private:
  nlohmann::json run_json() const;

  std::filesystem::path out_;
  std::filesystem::path folder_;
  bool made_out_ = false;
  std::atomic<bool> kept_any_{false};
  std::string command_;
  nlohmann::json config_;
  std::string run_key_;
  std::string run_time_;
  bool resumed_ = false;
  std::optional<nlohmann::json> outcome_;
};

// A double as a JSON string that reads back to the same bits (C's hexadecimal form, e.g.
// "0x1.8p+1"; "nan", "inf" and "-inf" too), and the reader of it; throws InputError naming
// `where` for another value.
nlohmann::json exact_json(double value);
double exact_double(const nlohmann::json& value, const std::string& where);

}  // namespace gaitcoach::robot
