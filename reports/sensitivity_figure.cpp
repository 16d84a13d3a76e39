#include "reports/sensitivity_figure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::reports {

FigureData sensitivity_figure(const std::vector<SensitivitySeries>& series,
                              const SensitivityFigureOptions& options) {
  const std::string where =
      options.title.empty() ? std::string("figure") : "figure '" + options.title + "'";
  if (series.empty()) throw InputError(where + ": no sources to plot");
  double x_lo = INFINITY, x_hi = -INFINITY;
  for (const auto& s : series) {
    const std::string at = where + ", source '" + s.source + "'";
    if (s.scale.empty()) throw InputError(at + ": no scales to plot");
    for (const auto* v : {&s.median_cm, &s.q25_cm, &s.q75_cm}) {
      if (v->size() != s.scale.size()) {
        throw InputError(at + ": " + std::to_string(v->size()) + " values for " +
                         std::to_string(s.scale.size()) + " scales");
      }
    }
    for (const auto* v : {&s.scale, &s.median_cm, &s.q25_cm, &s.q75_cm}) {
      for (double x : *v) {
        if (!std::isfinite(x)) throw InputError(at + ": a value is not finite");
      }
    }
    for (double x : s.scale) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  }

  FigureData data{
      std::make_unique<plot::Figure>(options.title, options.width_px, options.height_px), ""};
  plot::Axes& ax = data.figure->axes();
  // With one source there is no legend: the title names it.
  std::string title = options.subtitle;
  if (series.size() == 1) {
    title = series.front().source + (title.empty() ? "" : ": " + title);
  }
  ax.set_title(title);
  ax.set_x_label("scale of the source's magnitudes (1: as calibrated)");
  ax.set_y_label("median distance before falling (cm)");
  const double span = x_hi > x_lo ? x_hi - x_lo : 1.0;
  const double dodge = 0.012 * span;
  constexpr std::array<plot::Marker, 5> kMarkers{plot::Marker::kCircle, plot::Marker::kTriangle,
                                                 plot::Marker::kSquare, plot::Marker::kCross,
                                                 plot::Marker::kPlus};
  std::string csv = "source,scale,median_cm,q25_cm,q75_cm\n";
  const double n = static_cast<double>(series.size());
  for (std::size_t k = 0; k < series.size(); ++k) {
    const SensitivitySeries& s = series[k];
    // Points in order of scale, so that the line does not double back.
    std::vector<std::size_t> order(s.scale.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&s](std::size_t a, std::size_t b) { return s.scale[a] < s.scale[b]; });
    const double shift = (static_cast<double>(k) - (n - 1) / 2) * dodge;
    std::vector<double> x, median, q25, q75;
    for (std::size_t i : order) {
      x.push_back(s.scale[i] + shift);
      median.push_back(s.median_cm[i]);
      q25.push_back(s.q25_cm[i]);
      q75.push_back(s.q75_cm[i]);
      csv += csv_text(s.source) + "," + format_number(s.scale[i]) + "," +
             format_number(s.median_cm[i]) + "," + format_number(s.q25_cm[i]) + "," +
             format_number(s.q75_cm[i]) + "\n";
    }
    const plot::Color color = plot::palette_color(k % plot::palette_size());
    plot::LineStyle line;
    line.color = color;
    line.marker = kMarkers[k % kMarkers.size()];
    plot::ErrorBarStyle bars;
    bars.color = color;
    bars.marker = plot::Marker::kNone;
    bars.thickness_px = 1;
    bars.cap_px = 4;
    // The bars unnamed: the legend shows each source once, as its line and marker.
    ax.error_bars("", x, median, std::move(q25), std::move(q75), bars);
    ax.line(s.source, std::move(x), std::move(median), line);
  }
  if (options.course_cm && std::isfinite(*options.course_cm)) {
    ax.hline(*options.course_cm, "course end");
  }
  ax.set_y_limits(0.0, std::nullopt);
  data.csv = std::move(csv);
  return data;
}

}  // namespace gaitcoach::reports
