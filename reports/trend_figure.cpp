#include "reports/trend_figure.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::reports {
namespace {}  // namespace

FigureData trend_figure(const std::vector<TrendPoint>& points, const std::vector<TrendMark>& marks,
                        const TrendFigureOptions& options) {
  const std::string where =
      options.title.empty() ? std::string("trend figure") : "figure '" + options.title + "'";
  if (points.empty()) throw InputError(where + ": no runs to plot");
  std::map<std::int64_t, std::size_t> index_of;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrendPoint& p = points[i];
    const std::string run = where + ", run " + std::to_string(p.run_id);
    if (!std::isfinite(p.median_cm)) throw InputError(run + ": the median is not finite");
    if (!std::isfinite(p.finish_rate) || p.finish_rate < 0.0 || p.finish_rate > 1.0) {
      throw InputError(run + ": the finish rate is not a share in [0, 1]");
    }
    index_of.emplace(p.run_id, i);
  }
  std::map<std::size_t, std::string> mark_labels;  // by point index, labels joined
  for (const auto& m : marks) {
    const auto at = index_of.find(m.run_id);
    if (at == index_of.end()) {
      throw InputError(where + ": the mark '" + m.label + "' is on run " +
                       std::to_string(m.run_id) + ", which is not among the plotted runs");
    }
    std::string& label = mark_labels[at->second];
    label += (label.empty() ? "" : "; ") + m.label;
  }

  std::vector<double> run, median, finished_percent;
  std::string csv = "run,run_id,run_time,git_commit,trials,median_cm,finish_rate,marks\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrendPoint& p = points[i];
    run.push_back(static_cast<double>(i + 1));
    median.push_back(p.median_cm);
    finished_percent.push_back(100.0 * p.finish_rate);
    const auto m = mark_labels.find(i);
    const std::string labels = m != mark_labels.end() ? m->second : "";
    csv += std::to_string(i + 1) + "," + std::to_string(p.run_id) + "," + csv_text(p.run_time) +
           "," + csv_text(p.git_commit) + "," + std::to_string(p.trials) + "," +
           csv_number(p.median_cm) + "," + csv_number(p.finish_rate) + "," + csv_text(labels) +
           "\n";
  }

  FigureData data{
      std::make_unique<plot::Figure>(options.title, options.width_px, options.height_px, 2, 1),
      std::move(csv)};
  const plot::Color line_color(150, 90, 30);
  const plot::Color mark_color(40, 40, 200);
  const double x_lo = 0.5;
  // At least ten runs wide, so that the ticks fall on whole runs while the history is short.
  const double x_hi = static_cast<double>(std::max<std::size_t>(points.size(), 10)) + 0.5;
  const std::string x_label = "run (1 = oldest)";

  struct Panel {
    std::string title, y_label, series;
    const std::vector<double>* values;
  };
  const Panel panels[] = {
      {"median distance before falling", "median distance (cm)", "median", &median},
      {"trials that finished the course", "finished (%)", "finished", &finished_percent}};
  for (int k = 0; k < 2; ++k) {
    const Panel& panel = panels[k];
    plot::Axes& ax = data.figure->axes(k);
    ax.set_title(panel.title);
    ax.set_x_label(x_label);
    ax.set_y_label(panel.y_label);
    ax.set_x_limits(x_lo, x_hi);
    plot::LineStyle line;
    line.color = line_color;
    line.marker = plot::Marker::kCircle;
    ax.line(panel.series, run, *panel.values, line);
    if (!mark_labels.empty()) {
      std::vector<double> mx, my;
      for (const auto& [i, label] : mark_labels) {
        mx.push_back(run[i]);
        my.push_back((*panel.values)[i]);
        plot::RuleStyle rule;
        rule.color = mark_color;
        rule.thickness_px = 1;
        rule.dashed = false;
        ax.vline(run[i], k == 0 ? label : "", rule);
      }
      plot::MarkerStyle marker;
      marker.color = mark_color;
      marker.marker = plot::Marker::kSquare;
      marker.size_px = 7;
      ax.scatter("marked run", std::move(mx), std::move(my), marker);
    }
    if (k == 0) {
      if (options.course_cm && std::isfinite(*options.course_cm)) {
        ax.hline(*options.course_cm, "course end");
      }
      ax.set_y_limits(0.0, std::nullopt);
    } else {
      ax.set_y_limits(0.0, 100.0);
    }
  }
  return data;
}

FigureFiles write_trend_figure(const std::vector<TrendPoint>& points,
                               const std::vector<TrendMark>& marks,
                               const std::filesystem::path& png_path,
                               const TrendFigureOptions& options) {
  FigureData data = trend_figure(points, marks, options);
  return write_figure(data, png_path);
}

}  // namespace gaitcoach::reports
