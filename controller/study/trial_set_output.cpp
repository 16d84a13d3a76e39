#include "controller/study/trial_set_output.hpp"

#include "controller/loop/trial_record.hpp"
#include "controller/study/build_info.hpp"
#include "controller/uses.hpp"
#include "reports/evaluation_io.hpp"

namespace gaitcoach::controller {

std::int64_t write_trial_set(const EvaluationRun& run, const TrialSetOutput& output,
                             History& history) {
  for (std::size_t i = 0; i < run.trials.size(); ++i) {
    const EvaluatedTrial& trial = run.trials[i];
    if (const auto form = trial_csv_form(trial.recording)) {
      write_trial_csv(output.dir / "trials" / trial_csv_name(i), trial.record, *form);
    }
  }
  nlohmann::json extra = output.extra;
  extra["commit"] = git_commit();
  write_evaluation(output.dir, run.evaluation, extra);
  RunInfo info = output.info;
  info.git_commit = git_commit();
  return history.record(run.evaluation, info);
}

}  // namespace gaitcoach::controller
