#include "reports/figures.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "reports/png_write.hpp"
#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::reports {
namespace {

std::string figure_where(const std::string& title) {
  return title.empty() ? "figure" : "figure '" + title + "'";
}

void check_finite(const std::vector<double>& v, const std::string& where, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(where + ": " + what + " value " + std::to_string(i) +
                       " is not a finite number");
    }
  }
}

void check_length(const std::vector<double>& v, std::size_t n, const std::string& where,
                  const char* what, const char* of) {
  if (v.size() != n) {
    throw InputError(where + ": " + what + " has " + std::to_string(v.size()) +
                     " values but there are " + std::to_string(n) + " " + of);
  }
}

}  // namespace

std::string csv_number(double value) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

FigureFiles write_figure(FigureData& data, const std::filesystem::path& png_path) {
  if (png_path.extension() != ".png") {
    throw InputError("cannot write figure to '" + png_path.string() +
                     "': the file name must end in .png");
  }
  FigureFiles files{png_path, std::filesystem::path(png_path).replace_extension(".csv")};
  const std::string png = encode_png(data.figure->render(), files.png);
  write_file_atomic(files.png, png);
  write_file_atomic(files.csv, data.csv);
  return files;
}

// ---------------------------------------------------------------------------------------------
// (a) distance before falling

FigureData distance_figure(const std::vector<Evaluation>& evaluations,
                           const DistanceFigureOptions& options) {
  const std::string where = figure_where(options.title);
  if (evaluations.empty()) throw InputError(where + ": no evaluations to plot");
  for (const auto& e : evaluations) {
    const std::string series = where + ", series '" + e.policy + "'";
    if (e.trials.empty()) throw InputError(series + ": the evaluation has no trials");
    if (!std::isfinite(e.course_cm) || e.course_cm <= 0.0) {
      throw InputError(series + ": course_cm is not a positive finite length");
    }
    for (std::size_t i = 0; i < e.trials.size(); ++i) {
      if (!std::isfinite(e.trials[i].distance_cm)) {
        throw InputError(series + ": trial " + std::to_string(i) + " (seed " +
                         std::to_string(e.trials[i].seed) +
                         ") has a distance that is not a finite number");
      }
    }
  }

  // Labels: the policy, disambiguated by engine (then by position) when policies repeat.
  std::vector<std::string> labels;
  for (const auto& e : evaluations) labels.push_back(e.policy);
  auto repeated = [&](std::size_t i) {
    return std::count(labels.begin(), labels.end(), labels[i]) > 1;
  };
  std::vector<bool> dup(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) dup[i] = repeated(i);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (dup[i] && !evaluations[i].engine.empty()) labels[i] += " / " + evaluations[i].engine;
  }
  for (std::size_t i = 0; i < labels.size(); ++i) dup[i] = repeated(i);
  for (std::size_t i = 0, k = 0; i < labels.size(); ++i) {
    if (dup[i]) labels[i] += " #" + std::to_string(++k);
  }

  std::vector<plot::BoxGroup> groups;
  std::string csv =
      "label,policy,engine,trained_on,course_cm,trials,finished,whisker_low_cm,q1_cm,median_cm,"
      "q3_cm,whisker_high_cm,outliers_cm\n";
  double lowest = 0.0;
  std::set<double> courses;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const Evaluation& e = evaluations[i];
    const DistanceSummary summary = summarize(e);
    std::vector<double> distances;
    for (const auto& t : e.trials) distances.push_back(t.distance_cm);
    plot::BoxGroup g;
    g.label = labels[i];
    g.notes = {std::to_string(summary.finished) + "/" + std::to_string(summary.trials) +
               " finished"};
    g.stats = plot::box_stats(distances, options.whiskers, where + ", series '" + e.policy + "'");
    g.color = plot::policy_color(e.policy);
    lowest = std::min(lowest, g.stats.whisker_low);
    for (double o : g.stats.outliers) lowest = std::min(lowest, o);
    courses.insert(e.course_cm);

    std::string outliers;
    for (double o : g.stats.outliers) outliers += (outliers.empty() ? "" : ";") + csv_number(o);
    csv += csv_text(g.label) + "," + csv_text(e.policy) + "," + csv_text(e.engine) + "," +
           csv_text(e.trained_on) + "," + csv_number(e.course_cm) + "," +
           std::to_string(summary.trials) + "," + std::to_string(summary.finished) + "," +
           csv_number(g.stats.whisker_low) + "," + csv_number(g.stats.q1) + "," +
           csv_number(g.stats.median) + "," + csv_number(g.stats.q3) + "," +
           csv_number(g.stats.whisker_high) + "," + outliers + "\n";
    groups.push_back(std::move(g));
  }

  FigureData data{
      std::make_unique<plot::Figure>(options.title, options.width_px, options.height_px),
      std::move(csv)};
  plot::Axes& ax = data.figure->axes();
  const bool vertical = options.orientation == plot::Orientation::kVertical;
  const std::string value_label = "distance before falling (cm)";
  plot::BoxStyle style;
  style.orientation = options.orientation;
  ax.boxes(std::move(groups), style);
  // Distances start at the start line; only a robot that walked backwards goes below 0.
  const std::optional<double> lo = lowest >= 0.0 ? std::optional<double>(0.0) : std::nullopt;
  for (double course : courses) {
    const std::string label =
        courses.size() == 1 ? "course end" : "course end " + csv_number(course) + " cm";
    if (vertical) {
      ax.hline(course, label);
    } else {
      ax.vline(course, label);
    }
  }
  if (vertical) {
    ax.set_y_label(value_label);
    ax.set_y_limits(lo, std::nullopt);
  } else {
    ax.set_x_label(value_label);
    ax.set_x_limits(lo, std::nullopt);
  }
  return data;
}

FigureFiles write_distance_figure(const std::vector<Evaluation>& evaluations,
                                  const std::filesystem::path& png_path,
                                  const DistanceFigureOptions& options) {
  FigureData data = distance_figure(evaluations, options);
  return write_figure(data, png_path);
}

// ---------------------------------------------------------------------------------------------
// (b) sensor model

FigureData sensor_model_figure(const std::vector<double>& timestep,
                               const std::vector<SensorSeries>& sensors,
                               const SensorModelFigureOptions& options) {
  const std::string where = figure_where(options.title);
  if (timestep.empty()) throw InputError(where + ": no timesteps to plot");
  if (sensors.empty()) throw InputError(where + ": no sensors to plot");
  if (!std::isfinite(options.k_sigma) || options.k_sigma < 0.0) {
    throw InputError(where + ": k_sigma is not a non-negative finite number");
  }
  check_finite(timestep, where + ", series 'timestep'", "timestep");
  for (const auto& s : sensors) {
    const std::string series = where + ", series '" + s.name + "'";
    if (s.name.empty()) throw InputError(where + ": a sensor has no name");
    check_length(s.mean, timestep.size(), series, "mean", "timesteps");
    check_length(s.sigma, timestep.size(), series, "sigma", "timesteps");
    check_finite(s.mean, series, "mean");
    check_finite(s.sigma, series, "sigma");
    for (std::size_t i = 0; i < s.sigma.size(); ++i) {
      if (s.sigma[i] < 0.0) {
        throw InputError(series + ": sigma value " + std::to_string(i) + " is negative");
      }
    }
  }

  const int n = static_cast<int>(sensors.size());
  const int cols = n <= 3 ? n : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  const int height = options.height_px > 0 ? options.height_px : 600 + 300 * (rows - 1);

  std::string csv = "sensor,unit,timestep,mean,sigma,lower,upper\n";
  FigureData data{
      std::make_unique<plot::Figure>(options.title, options.width_px, height, rows, cols), ""};
  const std::string k = csv_number(options.k_sigma);
  const plot::Color mean_color(150, 60, 40);
  const plot::Color band_color(220, 150, 80);
  for (int i = 0; i < n; ++i) {
    const SensorSeries& s = sensors[static_cast<std::size_t>(i)];
    std::vector<double> lower(s.mean.size()), upper(s.mean.size());
    for (std::size_t t = 0; t < s.mean.size(); ++t) {
      lower[t] = s.mean[t] - options.k_sigma * s.sigma[t];
      upper[t] = s.mean[t] + options.k_sigma * s.sigma[t];
      csv += csv_text(s.name) + "," + csv_text(s.unit) + "," + csv_number(timestep[t]) + "," +
             csv_number(s.mean[t]) + "," + csv_number(s.sigma[t]) + "," + csv_number(lower[t]) +
             "," + csv_number(upper[t]) + "\n";
    }
    plot::Axes& ax = data.figure->axes(i);
    ax.set_title(s.name);
    ax.set_x_label(options.x_label);
    ax.set_y_label(s.unit.empty() ? s.name : s.name + " (" + s.unit + ")");
    plot::BandStyle band;
    band.color = band_color;
    band.opacity = 0.35;
    ax.band("mean -/+ " + k + " sigma", timestep, std::move(lower), std::move(upper), band);
    plot::LineStyle line;
    line.color = mean_color;
    ax.line("mean", timestep, s.mean, line);
  }
  data.csv = std::move(csv);
  return data;
}

FigureFiles write_sensor_model_figure(const std::vector<double>& timestep,
                                      const std::vector<SensorSeries>& sensors,
                                      const std::filesystem::path& png_path,
                                      const SensorModelFigureOptions& options) {
  FigureData data = sensor_model_figure(timestep, sensors, options);
  return write_figure(data, png_path);
}

// ---------------------------------------------------------------------------------------------
// (c) time series

FigureData time_series_figure(const std::vector<TimeSeriesPanel>& panels,
                              const TimeSeriesFigureOptions& options) {
  const std::string where = figure_where(options.title);
  if (panels.empty()) throw InputError(where + ": no panels to plot");
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (const auto& p : panels) {
    const std::string panel = where + ", panel '" + p.title + "'";
    if (p.time_s.empty()) throw InputError(panel + ": no time samples to plot");
    if (p.series.empty()) throw InputError(panel + ": no series to plot");
    check_finite(p.time_s, panel + ", series 'time_s'", "time_s");
    for (const auto& s : p.series) {
      const std::string series = panel + ", series '" + s.name + "'";
      check_length(s.values, p.time_s.size(), series, "values", "time samples");
      check_finite(s.values, series, "values");
      for (double v : s.values) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }

  // One colour and marker per name across panels.
  std::map<std::string, plot::Color> colors;
  std::map<std::string, plot::Marker> markers;
  constexpr std::array<plot::Marker, 5> kMarkers{plot::Marker::kCircle, plot::Marker::kTriangle,
                                                 plot::Marker::kSquare, plot::Marker::kCross,
                                                 plot::Marker::kPlus};
  std::size_t next_color = 0;
  for (const auto& p : panels) {
    for (const auto& s : p.series) {
      const auto fixed_color = options.colors.find(s.name);
      if (fixed_color != options.colors.end() && !colors.count(s.name)) {
        colors[s.name] = fixed_color->second;
        markers[s.name] = kMarkers[markers.size() % kMarkers.size()];
      }
    }
  }
  for (const auto& p : panels) {
    for (const auto& s : p.series) {
      if (colors.count(s.name)) continue;
      colors[s.name] = plot::has_policy_color(s.name) ? plot::policy_color(s.name)
                                                      : plot::palette_color(next_color++);
      markers[s.name] = kMarkers[markers.size() % kMarkers.size()];
    }
  }

  const int n = static_cast<int>(panels.size());
  const int height = options.height_px > 0 ? options.height_px : (n == 1 ? 600 : 330 * n);
  FigureData data{std::make_unique<plot::Figure>(options.title, options.width_px, height, n, 1),
                  ""};
  std::string csv = "panel,series,time_s,value\n";
  std::optional<plot::TickRange> shared;
  if (options.share_y && n > 1) {
    if (!(lo < hi)) {
      const double d = lo != 0.0 ? std::abs(lo) * 0.1 : 1.0;
      lo -= d;
      hi += d;
    }
    const double pad = 0.04 * (hi - lo);
    shared = plot::nice_range(lo - pad, hi + pad, 7);
  }
  for (int i = 0; i < n; ++i) {
    const TimeSeriesPanel& p = panels[static_cast<std::size_t>(i)];
    plot::Axes& ax = data.figure->axes(i);
    ax.set_title(p.title);
    ax.set_x_label(options.x_label);
    ax.set_y_label(p.y_label);
    if (shared) ax.set_y_limits(shared->range.lo, shared->range.hi);
    for (const auto& s : p.series) {
      plot::LineStyle style;
      style.color = colors[s.name];
      if (options.markers) {
        style.marker = markers[s.name];
        style.marker_size_px = options.marker_size_px;
      }
      ax.line(s.name, p.time_s, s.values, style);
      for (std::size_t t = 0; t < p.time_s.size(); ++t) {
        csv += csv_text(p.title) + "," + csv_text(s.name) + "," + csv_number(p.time_s[t]) + "," +
               csv_number(s.values[t]) + "\n";
      }
    }
  }
  data.csv = std::move(csv);
  return data;
}

FigureFiles write_time_series_figure(const std::vector<TimeSeriesPanel>& panels,
                                     const std::filesystem::path& png_path,
                                     const TimeSeriesFigureOptions& options) {
  FigureData data = time_series_figure(panels, options);
  return write_figure(data, png_path);
}

}  // namespace gaitcoach::reports
