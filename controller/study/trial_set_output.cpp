#include "controller/study/trial_set_output.hpp"

#include "controller/loop/trial_record.hpp"
#include "controller/study/build_info.hpp"
#include "controller/uses.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/json_file.hpp"
#include "robot/io/text_file.hpp"

namespace gaitcoach::controller {
namespace {

std::string trial_entry_name(std::size_t index) {
  std::string name = trial_csv_name(index);
  return name.substr(0, name.size() - 4);  // without ".csv"
}

std::string recording_word(TrialRecording recording) {
  switch (recording) {
    case TrialRecording::kNone:
      return "none";
    case TrialRecording::kPath:
      return "path";
    case TrialRecording::kFull:
      return "full";
  }
  return "none";
}

std::int64_t record_and_write(const EvaluationRun& run, const TrialSetOutput& output,
                              History& history, const RunInfo& info) {
  nlohmann::json extra = output.extra;
  extra["commit"] = git_commit();
  write_evaluation(output.dir, run.evaluation, extra);
  RunInfo row = info;
  row.git_commit = git_commit();
  return history.record(run.evaluation, row);
}

}  // namespace

std::string JournalTrialStore::entry_name(std::size_t index) const {
  return prefix_ + trial_entry_name(index);
}

std::optional<EvaluatedTrial> JournalTrialStore::kept(std::size_t index) const {
  const std::string name = entry_name(index);
  const std::optional<nlohmann::json> j = journal_.entry(name);
  if (!j) return std::nullopt;
  const std::string where = journal_.file(name + ".json").string();
  if (!j->is_object()) throw InputError(where + ": not a JSON object");
  EvaluatedTrial t;
  t.result.seed = json_field<std::uint64_t>(*j, "seed", where);
  t.result.distance_cm = exact_double(json_field<nlohmann::json>(*j, "distance_cm", where), where);
  t.result.fell = json_field<bool>(*j, "fell", where);
  t.result.time_s = exact_double(json_field<nlohmann::json>(*j, "time_s", where), where);
  t.result.fall_direction =
      fall_direction_from_string(json_field<std::string>(*j, "fall_direction", where));
  t.result.control_cycles = json_field<long>(*j, "control_cycles", where);
  if (j->contains("corrected_cycles")) {
    t.result.corrected_cycles = json_field<long>(*j, "corrected_cycles", where);
  }
  t.timed_out = json_field<bool>(*j, "timed_out", where);
  if (j->contains("perturbed_at_s")) {
    t.perturbed_at_s = exact_double((*j)["perturbed_at_s"], where);
  }
  t.recording = trial_recording_from_string(json_field<std::string>(*j, "recording", where));
  std::error_code ec;
  if (trial_csv_form(t.recording) && !std::filesystem::exists(journal_.file(name + ".csv"), ec)) {
    throw InputError(where + ": its record " + name + ".csv is missing");
  }
  ++kept_count_;
  return t;
}

void JournalTrialStore::keep(std::size_t index, const EvaluatedTrial& trial) {
  const std::string name = entry_name(index);
  if (const auto form = trial_csv_form(trial.recording)) {
    write_trial_csv(journal_.file(name + ".csv"), trial.record, *form);
  }
  const TrialResult& r = trial.result;
  nlohmann::json j = {{"seed", r.seed},
                      {"distance_cm", exact_json(r.distance_cm)},
                      {"fell", r.fell},
                      {"time_s", exact_json(r.time_s)},
                      {"fall_direction", to_string(r.fall_direction)},
                      {"control_cycles", r.control_cycles},
                      {"timed_out", trial.timed_out},
                      {"recording", recording_word(trial.recording)}};
  if (r.corrected_cycles) j["corrected_cycles"] = *r.corrected_cycles;
  if (trial.perturbed_at_s) j["perturbed_at_s"] = exact_json(*trial.perturbed_at_s);
  journal_.keep(name, j);
}

std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history) {
  for (std::size_t i = 0; i < run.trials.size(); ++i) {
    const EvaluatedTrial& trial = run.trials[i];
    if (const auto form = trial_csv_form(trial.recording)) {
      write_trial_csv(output.dir / "trials" / trial_csv_name(i), trial.record, *form);
    }
  }
  return record_and_write(run, output, history, output.info);
}

std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history, RunJournal& journal) {
  for (std::size_t i = 0; i < run.trials.size(); ++i) {
    if (!trial_csv_form(run.trials[i].recording)) continue;
    std::filesystem::create_directories(output.dir / "trials");
    write_file_atomic(output.dir / "trials" / trial_csv_name(i),
                      read_text_file(journal.file(trial_entry_name(i) + ".csv")));
  }
  RunInfo info = output.info;
  info.run_key = journal.run_key();
  info.run_time = journal.run_time();
  const std::int64_t run_id = record_and_write(run, output, history, info);
  journal.finish({{"history", history.path().string()}, {"run_id", run_id}});
  return run_id;
}

}  // namespace gaitcoach::controller
