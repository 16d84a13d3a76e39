#include <iostream>
#include <sstream>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/trial_film.hpp"
#include "controller/cli/uses.hpp"
#include "controller/study/run_report.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/figures.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::cli {
namespace {

std::string summary_markdown(const std::vector<Evaluation>& evaluations) {
  std::ostringstream md;
  md << "# Distance before falling\n\n"
     << "| policy | engine | trials | median (cm) | q1 (cm) | q3 (cm) | min (cm) | max (cm) | "
        "finished |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  md.setf(std::ios::fixed);
  md.precision(1);
  for (const auto& e : evaluations) {
    const DistanceSummary s = summarize(e);
    md << "| " << e.policy << " | " << (e.engine.empty() ? "-" : e.engine) << " | " << s.trials
       << " | " << s.median_cm << " | " << s.q1_cm << " | " << s.q3_cm << " | " << s.min_cm << " | "
       << s.max_cm << " | " << s.finished << "/" << s.trials << " |\n";
  }
  return md.str();
}

int run_run_report(const Args& args, const std::filesystem::path& out) {
  if (!args.all("evaluations").empty() || !args.positional().empty()) {
    throw InputError("gaitcoach report: give either --run DIR or --evaluations DIR..., not both");
  }
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  RunReportOptions options;
  if (!args.has("no-films")) options.filmer = sim_trial_filmer(model, config);
  const RunReport report = write_run_report(args.str("run"), out, options);
  for (const auto& n : report.notes) std::cerr << "report: " << n << "\n";
  std::cout << report.index_html.string() << "\n";
  return 0;
}

int run_report(const Args& args) {
  const std::filesystem::path out = args.str("out");
  if (out.empty()) throw InputError("gaitcoach report: give --out REPORT_DIR");
  if (args.has("run")) return run_run_report(args, out);
  std::vector<std::string> dirs = args.all("evaluations");
  for (const auto& p : args.positional()) dirs.push_back(p);
  if (dirs.empty()) throw InputError("gaitcoach report: give --run DIR or --evaluations DIR...");
  std::vector<Evaluation> evaluations;
  for (const auto& d : dirs) evaluations.push_back(read_evaluation(d));
  std::filesystem::create_directories(out);
  write_distance_figure(evaluations, out / "distance.png");
  write_file_atomic(out / "summary.md", summary_markdown(evaluations));
  std::cout << (out / "distance.png").string() << "\n" << (out / "summary.md").string() << "\n";
  return 0;
}

}  // namespace

Command report_command() {
  Command c;
  c.name = "report";
  c.takes_positional = true;
  c.summary = "write the report of a pipeline run (index.html, figures, summary.md)";
  c.usage = "--run DIR --out REPORT_DIR  |  --evaluations DIR... --out REPORT_DIR";
  c.description =
      "With --run: reads a `gaitcoach pipeline` run folder and writes REPORT_DIR/index.html (a\n"
      "page that opens from disk, no scripts), summary.md and every figure as PNG with the CSV\n"
      "of what it plots; the filmstrips of each policy's worst and best trial are re-simulated\n"
      "(use the simulation flags the run was made with). A figure whose data the run lacks is\n"
      "left out and named. With --evaluations: the box plot of distance before falling and a\n"
      "summary table of evaluation directories written by `gaitcoach evaluate`.";
  c.flags = {{"run", "DIR", "a pipeline run folder (summary.json)", ""},
             {"evaluations", "DIR", "an evaluation directory", "", true},
             {"out", "REPORT_DIR", "where the report goes", ""},
             {"no-films", "", "with --run: no filmstrips (no re-simulation)", ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_report;
  return c;
}

}  // namespace gaitcoach::cli
