#include "controller/regress/regress_output.hpp"

#include <algorithm>
#include <cstdio>

#include "controller/regress/regress_json.hpp"
#include "controller/uses.hpp"
#include "reports/trend_figure.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/formatted.hpp"

namespace gaitcoach::controller {
namespace {

std::string cm(double value) {
  return formatted("%.1f", value);
}

std::string p_value(double p) {
  return formatted("%.2g", p);
}

std::string finishes(const Evaluation& e) {
  const DistanceSummary s = summarize(e);
  return std::to_string(s.finished) + "/" + std::to_string(s.trials);
}

// "~" unless the distance test is significant; never a percentage for a change within noise.
std::string change(const CellReport& c) {
  if (!c.comparison || c.comparison->distance_change == Change::kNone) return "~";
  const MannWhitneyResult& d = c.comparison->distance;
  std::string s = formatted("%+.1f cm", d.median_change);
  if (d.median_change_percent) s += " (" + formatted("%+.1f%%", *d.median_change_percent) + ")";
  return s;
}

const std::vector<std::string>& header() {
  static const std::vector<std::string> h{"cell",
                                          "baseline median (cm)",
                                          "current median (cm)",
                                          "change",
                                          "p (distance)",
                                          "finishes",
                                          "p (finishes)",
                                          "same seeds: shorter / further / tied",
                                          "verdict"};
  return h;
}

std::vector<std::string> row(const CellReport& c) {
  const std::string dash = "-";
  std::vector<std::string> r{c.cell.name};
  r.push_back(c.baseline ? cm(summarize(c.baseline->evaluation).median_cm) : dash);
  r.push_back(c.current ? cm(summarize(*c.current).median_cm) : dash);
  r.push_back(c.comparison ? change(c) : dash);
  r.push_back(c.comparison ? p_value(c.comparison->distance.p_two_sided) : dash);
  r.push_back((c.baseline ? finishes(c.baseline->evaluation) : dash) + " -> " +
              (c.current ? finishes(*c.current) : dash));
  r.push_back(c.comparison ? p_value(c.comparison->finishes.p_two_sided) : dash);
  r.push_back(c.paired
                  ? std::to_string(c.paired->shorter) + " / " + std::to_string(c.paired->further) +
                        " / " + std::to_string(c.paired->tied)
                  : dash);
  r.push_back(to_string(c.verdict));
  return r;
}

std::vector<std::string> notes(const RegressReport& report) {
  std::vector<std::string> out;
  for (const auto& c : report.cells) {
    if (!c.error.empty()) out.push_back(c.cell.name + ": did not run: " + c.error);
    if (!c.missing_baseline.empty())
      out.push_back(c.cell.name + ": no baseline: " + c.missing_baseline);
    if (c.verdict == CellVerdict::kMixed) {
      out.push_back(c.cell.name +
                    ": mixed: one test is significantly worse and the other significantly better; "
                    "counted as a regression");
    }
    if (c.config_changed) {
      out.push_back(c.cell.name + ": the baseline ran with another configuration (hash " +
                    c.baseline->config_hash + ", now " + c.config_hash + ")");
    }
  }
  return out;
}

std::string summary_line(const RegressReport& r) {
  std::string s = r.scenario;
  if (r.regress_run_id != 0) s += ", regress run " + std::to_string(r.regress_run_id);
  s += ": " + std::to_string(r.cells.size()) + " cells, " +
       std::to_string(r.count(CellVerdict::kNoChange)) + " ~, " +
       std::to_string(r.count(CellVerdict::kRegressed)) + " regressed, " +
       std::to_string(r.count(CellVerdict::kImproved)) + " improved, " +
       std::to_string(r.count(CellVerdict::kMixed)) + " mixed, " +
       std::to_string(r.count(CellVerdict::kNoBaseline)) + " without baseline, " +
       std::to_string(r.count(CellVerdict::kError)) + " errors (alpha " + formatted("%g", r.alpha) +
       "; baseline " + r.baseline + ")";
  return s;
}

std::string comparison_numbers(const CellReport& c) {
  const StabilityComparison& k = *c.comparison;
  std::string s = "median " + cm(k.distance.median_a) + " -> " + cm(k.distance.median_b) + " cm (" +
                  formatted("%+.1f cm", k.distance.median_change);
  if (k.distance.median_change_percent) {
    s += ", " + formatted("%+.1f%%", *k.distance.median_change_percent);
  }
  s += "), Mann-Whitney U p = " + p_value(k.distance.p_two_sided) + " (" +
       to_string(k.distance_change) + "); finished " + finishes(c.baseline->evaluation) + " -> " +
       finishes(*c.current) + ", Fisher p = " + p_value(k.finishes.p_two_sided) + " (" +
       to_string(k.finish_change) + ")";
  if (c.paired) {
    const PairedComparison& p = *c.paired;
    s += "; on the same seeds shorter in " + std::to_string(p.shorter) + ", further in " +
         std::to_string(p.further) + ", within " + formatted("%g", p.tie_cm) + " cm in " +
         std::to_string(p.tied) + " (sign test p = " + p_value(p.distance.p_two_sided) + ")";
  }
  return s;
}

std::string markdown_cell(std::string text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '\n')
      out += ' ';
    else
      out += ch;
  }
  return out;
}

}  // namespace

std::string regress_table(const RegressReport& report) {
  std::vector<std::vector<std::string>> rows{header()};
  for (const auto& c : report.cells) rows.push_back(row(c));
  std::vector<std::size_t> width(header().size(), 0);
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t k = 0; k < r.size(); ++k) {
      std::string cell = r[k];
      if (k + 1 < r.size()) cell.resize(width[k], ' ');
      line += (k == 0 ? "" : "  ") + cell;
    }
    out += line + "\n";
  }
  for (const auto& n : notes(report)) out += "note: " + n + "\n";
  out += summary_line(report) + "\n";
  return out;
}

std::string regress_markdown(const RegressReport& report,
                             const std::vector<std::string>& trend_cells) {
  std::string md = "# Stability regression: " + report.scenario + "\n\n";
  md += "- scenario file: `" + report.scenario_file.string() + "`\n";
  if (report.regress_run_id != 0) {
    md += "- regress run: " + std::to_string(report.regress_run_id) + " (`--baseline " +
          std::to_string(report.regress_run_id) + "` compares with it)\n";
  }
  md += "- run time: " + report.run_time + ", commit " + report.git_commit + "\n";
  md += "- baseline: " + report.baseline +
        (report.baseline_updated ? " (this run is now the "
                                   "marked baseline)"
                                 : "") +
        "\n";
  md += "- alpha: " + formatted("%g", report.alpha) +
        "; a change is shown only when its test is significant, otherwise `~`\n\n";
  md += "|";
  for (const auto& h : header()) md += " " + h + " |";
  md += "\n|";
  for (std::size_t k = 0; k < header().size(); ++k) md += k == 0 ? "---|" : "---:|";
  md += "\n";
  for (const auto& c : report.cells) {
    md += "|";
    auto r = row(c);
    const bool linked =
        std::find(trend_cells.begin(), trend_cells.end(), c.cell.name) != trend_cells.end();
    if (linked) r[0] = "[" + r[0] + "](#trend-" + c.cell.name + ")";
    if (fails(c.verdict)) r.back() = "**" + r.back() + "**";
    for (const auto& v : r) md += " " + markdown_cell(v) + " |";
    md += "\n";
  }
  md += "\n";
  const auto n = notes(report);
  if (!n.empty()) {
    md += "Notes:\n\n";
    for (const auto& line : n) md += "- " + markdown_cell(line) + "\n";
    md += "\n";
  }
  md += summary_line(report) + "\n";
  if (!trend_cells.empty()) {
    md +=
        "\n## Trends\n\nMedian distance and finish rate per run of each cell in the history, "
        "the baseline compared with marked.\n";
    for (const auto& cell : trend_cells) {
      md += "\n<a id=\"trend-" + cell + "\"></a>\n### " + cell + "\n\n![trend of " + cell +
            "](trend_" + cell + ".png)\n\n[numbers](trend_" + cell + ".csv)\n";
    }
  }
  return md;
}

JUnitSuite regress_junit(const RegressReport& report) {
  JUnitSuite suite;
  suite.name = report.scenario;
  suite.timestamp = report.run_time;
  if (!suite.timestamp.empty() && suite.timestamp.back() == 'Z') suite.timestamp.pop_back();
  for (const auto& c : report.cells) {
    JUnitCase k;
    k.classname = report.scenario;
    k.name = c.cell.name;
    k.time_s = c.wall_time_s;
    const std::string facts = "cycle " + c.cell.cycle.string() + ", policy " + c.cell.policy +
                              ", " + std::to_string(c.cell.trials) + " trials on " +
                              formatted("%g", c.cell.course_m) + " m, seed " +
                              std::to_string(c.cell.seed) + ", uncertainty " + c.cell.uncertainty +
                              ", physics " + c.cell.physics +
                              (c.run_id ? ", history run " + std::to_string(c.run_id) : "");
    if (c.comparison) {
      const std::string numbers = comparison_numbers(c);
      if (fails(c.verdict)) {
        k.failure = JUnitProblem{
            c.cell.name + " " + to_string(c.verdict) + ": " + numbers + "; alpha " +
                formatted("%g", report.alpha),
            "regression", numbers + "\nbaseline: " + c.baseline->source + "\n" + facts + "\n"};
      } else {
        k.system_out = to_string(c.verdict) + ": " + numbers + "\nbaseline: " + c.baseline->source +
                       "\n" + facts + "\n";
      }
    } else if (c.verdict == CellVerdict::kError) {
      k.error = JUnitProblem{c.cell.name + " did not run: " + c.error, "error", facts + "\n"};
    } else {
      k.skipped = "no baseline: " + c.missing_baseline;
      k.system_out = facts + "\n";
    }
    suite.cases.push_back(std::move(k));
  }
  return suite;
}

void write_regress_outputs(const std::filesystem::path& dir, const RegressReport& report,
                           const History& history) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "regress.json", regress_to_json(report).dump(2) + "\n");
  std::vector<std::string> trend_cells;
  for (const auto& c : report.cells) {
    const auto points = cell_trend(history, report.scenario, c.cell.name);
    if (points.empty()) continue;
    const auto in_points = [&](std::int64_t id) {
      return std::any_of(points.begin(), points.end(),
                         [&](const TrendPoint& p) { return p.run_id == id; });
    };
    std::vector<TrendMark> marks;
    if (const auto marked = history.baseline(c.cell.name);
        marked && marked->info.scenario == report.scenario && in_points(marked->run_id)) {
      marks.push_back({marked->run_id, "marked baseline"});
    }
    if (c.baseline && c.baseline->run_id && in_points(*c.baseline->run_id)) {
      marks.push_back({*c.baseline->run_id, "compared with"});
    }
    TrendFigureOptions options;
    options.title = c.cell.name + " (" + report.scenario + ")";
    options.course_cm = 100.0 * c.cell.course_m;
    write_trend_figure(points, marks, dir / ("trend_" + c.cell.name + ".png"), options);
    trend_cells.push_back(c.cell.name);
  }
  write_file_atomic(dir / "regress.md", regress_markdown(report, trend_cells));
}

}  // namespace gaitcoach::controller
