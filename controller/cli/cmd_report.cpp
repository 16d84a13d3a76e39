#include <iostream>
#include <sstream>

#include "controller/cli/command.hpp"
#include "reports/atomic_write.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/figures.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {
namespace {

std::string summary_markdown(const std::vector<Evaluation>& evaluations) {
  std::ostringstream md;
  md << "# Distance before falling\n\n"
     << "| policy | engine | trials | median (cm) | q1 (cm) | q3 (cm) | min (cm) | max (cm) | finished |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  md.setf(std::ios::fixed);
  md.precision(1);
  for (const auto& e : evaluations) {
    const DistanceSummary s = summarize(e);
    md << "| " << e.policy << " | " << (e.engine.empty() ? "-" : e.engine) << " | " << s.trials
       << " | " << s.median_cm << " | " << s.q1_cm << " | " << s.q3_cm << " | " << s.min_cm
       << " | " << s.max_cm << " | " << s.finished << "/" << s.trials << " |\n";
  }
  return md.str();
}

int run_report(const Args& args) {
  const std::filesystem::path out = args.str("out");
  std::vector<std::string> dirs = args.all("evaluations");
  for (const auto& p : args.positional()) dirs.push_back(p);
  if (dirs.empty()) throw InputError("gaitcoach report: give --evaluations DIR...");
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
  c.summary = "draw the box plot of distance before falling per policy, and a summary table";
  c.usage = "--evaluations DIR... --out REPORT_DIR";
  c.description = "Reads evaluation directories written by `gaitcoach evaluate`.";
  c.flags = {{"evaluations", "DIR", "an evaluation directory", "", true},
             {"out", "REPORT_DIR", "where the report goes", ""}};
  c.run = run_report;
  return c;
}

}  // namespace gaitcoach::cli
