#include "robot/io/run_journal.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <system_error>

#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/json_file.hpp"
#include "robot/io/text_file.hpp"

namespace gaitcoach::robot {
namespace {

constexpr const char* kRunFile = "run.json";

std::string new_run_key() {
  std::random_device device;
  std::string key;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(device()));
    key += part;
  }
  return key;
}

std::string quoted(const std::filesystem::path& path) {
  return "'" + path.string() + "'";
}

// A setting as the user typed it: a string as it is, anything else in JSON.
std::string shown(const nlohmann::json& value) {
  if (value.is_null()) return "(not given)";
  if (value.is_string()) return value.get<std::string>();
  return value.dump();
}

void check_same_config(const std::filesystem::path& out, const nlohmann::json& was,
                       const nlohmann::json& now) {
  if (was == now) return;
  if (!was.is_object() || !now.is_object()) {
    throw InputError("--resume: " + quoted(out) +
                     " was started with another configuration; run without --resume to start "
                     "again");
  }
  // The first setting, in the order given, that differs or is given on one side only.
  const auto same = [&](const std::string& key) {
    const nlohmann::json a = was.contains(key) ? was[key] : nlohmann::json();
    const nlohmann::json b = now.contains(key) ? now[key] : nlohmann::json();
    if (a == b) return;
    throw InputError("--resume: " + quoted(out) + " was started with " + key + " " + shown(a) +
                     ", not " + shown(b) + "; run without --resume to start again");
  };
  for (const auto& [key, value] : now.items()) same(key);
  for (const auto& [key, value] : was.items()) same(key);
}

void remove_entries(const std::filesystem::path& folder) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    if (e.path().filename() != kRunFile) std::filesystem::remove_all(e.path(), ec);
  }
}

}  // namespace

RunJournal::RunJournal(const std::filesystem::path& out, const std::string& command,
                       const nlohmann::json& config, const std::string& run_time, bool resume)
    : out_(out), folder_(out / kFolder), command_(command), config_(config) {
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec)) {
    throw InputError("--out " + quoted(out) + " exists and is not a directory");
  }
  const std::filesystem::path run_file = folder_ / kRunFile;
  if (resume && std::filesystem::exists(run_file, ec)) {
    const nlohmann::json j = read_json_file(run_file);
    const std::string where = run_file.string();
    if (!j.is_object() || !j.contains("command") || !j["command"].is_string() ||
        !j.contains("run_key") || !j["run_key"].is_string() || !j.contains("run_time") ||
        !j["run_time"].is_string() || !j.contains("config")) {
      throw InputError(where +
                       ": not a gaitcoach run journal (command, run_key, run_time, config); run "
                       "without --resume to start again");
    }
    if (j["command"] != command) {
      throw InputError("--resume: " + quoted(out) + " holds a run of gaitcoach " +
                       j["command"].get<std::string>() + ", not of gaitcoach " + command);
    }
    check_same_config(out, j["config"], config);
    run_key_ = j["run_key"].get<std::string>();
    run_time_ = j["run_time"].get<std::string>();
    resumed_ = true;
    remove_stale_temporaries(out);
    if (j.contains("finished")) {
      outcome_ = j["finished"];
      remove_entries(folder_);  // a run killed while it removed them
    }
    return;
  }
  made_out_ = !std::filesystem::exists(out, ec);
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError("cannot create " + quoted(out) + ": " + ec.message());
  remove_stale_temporaries(out);
  std::filesystem::remove_all(folder_, ec);
  if (ec)
    throw InputError("cannot remove the old journal " + quoted(folder_) + ": " + ec.message());
  std::filesystem::create_directory(folder_, ec);
  if (ec) throw InputError("cannot create " + quoted(folder_) + ": " + ec.message());
  run_key_ = new_run_key();
  run_time_ = run_time;
  write_file_atomic(run_file, run_json().dump(2) + "\n");
}

RunJournal::~RunJournal() {
  if (resumed_ || outcome_ || kept_any_) return;
  std::error_code ignored;
  std::filesystem::remove_all(made_out_ ? out_ : folder_, ignored);
}

nlohmann::json RunJournal::run_json() const {
  nlohmann::json j = {
      {"command", command_}, {"run_key", run_key_}, {"run_time", run_time_}, {"config", config_}};
  if (outcome_) j["finished"] = *outcome_;
  return j;
}

std::optional<nlohmann::json> RunJournal::entry(const std::string& name) const {
  const std::filesystem::path path = file(name + ".json");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  return read_json_file(path);
}

void RunJournal::keep(const std::string& name, const nlohmann::json& entry) {
  write_file_atomic(file(name + ".json"), entry.dump() + "\n");
  kept_any_ = true;
}

int RunJournal::adopt(const RunJournal& other, const std::vector<std::string>& skip) {
  std::vector<std::filesystem::path> files, entries;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(other.folder_, ec)) {
    const std::string name = e.path().filename().string();
    // run.json is the other run's own; a name starting with '.' is a writer's temporary file.
    if (!e.is_regular_file() || name == kRunFile || name.front() == '.') continue;
    const std::string stem = e.path().stem().string();
    if (std::find(skip.begin(), skip.end(), stem) != skip.end()) continue;
    if (std::filesystem::exists(file(name), ec)) continue;
    (e.path().extension() == ".json" ? entries : files).push_back(e.path());
  }
  if (ec)
    throw InputError("cannot read the journal " + quoted(other.folder_) + ": " + ec.message());
  for (const auto& f : files) write_file_atomic(file(f.filename().string()), read_text_file(f));
  for (const auto& f : entries) write_file_atomic(file(f.filename().string()), read_text_file(f));
  if (!entries.empty()) kept_any_ = true;
  return static_cast<int>(entries.size());
}

void RunJournal::finish(const nlohmann::json& outcome) {
  outcome_ = outcome;
  write_file_atomic(file(kRunFile), run_json().dump(2) + "\n");
  remove_entries(folder_);
}

void RunJournal::finish_staged(const std::filesystem::path& staged, const nlohmann::json& outcome) {
  outcome_ = outcome;
  std::error_code ec;
  std::filesystem::create_directories(staged / kFolder, ec);
  if (ec) throw InputError("cannot create " + quoted(staged / kFolder) + ": " + ec.message());
  write_file_atomic(staged / kFolder / kRunFile, run_json().dump(2) + "\n");
}

nlohmann::json exact_json(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%a", value);
  return std::string(text);
}

double exact_double(const nlohmann::json& value, const std::string& where) {
  if (value.is_string()) {
    const std::string text = value.get<std::string>();
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (!text.empty() && end == text.c_str() + text.size()) return v;
  }
  throw InputError(where + ": " + value.dump() + " is not a number in the journal's exact form");
}

}  // namespace gaitcoach::robot
