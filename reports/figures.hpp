#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "reports/plot.hpp"
#include "reports/results.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// The report's figures, composed from plot primitives. Each comes as a drawing plus the CSV of
// exactly the numbers it draws; write_figure writes both. Bad input (nothing to plot, a NaN or
// infinite value, mismatched lengths) throws InputError naming the figure and the series, before
// anything is drawn or written.

struct FigureData {
  std::unique_ptr<plot::Figure> figure;
  std::string csv;
};

struct FigureFiles {
  std::filesystem::path png;
  std::filesystem::path csv;  // the PNG's path with the extension .csv
};

// Renders the figure and writes the PNG and the CSV beside it, each to a temporary file renamed
// into place. `png_path` must end in ".png". Both are encoded before either is written.
FigureFiles write_figure(FigureData& data, const std::filesystem::path& png_path);

// (a) Distance before falling per evaluation, one box per evaluation in the given order,
// coloured by policy (plot::policy_color). Boxes show the quartiles and median of summarize();
// whiskers at the minimum and maximum (or Tukey's, with outliers as plus signs). A dashed line
// marks the course length ("course end"); under each label, "<finished>/<trials> finished".
// The label is the policy, with "/ <engine>" added when two evaluations share a policy.
// CSV columns: label,policy,engine,trained_on,course_cm,trials,finished,whisker_low_cm,q1_cm,
// median_cm,q3_cm,whisker_high_cm,outliers_cm (outliers separated by ';').
struct DistanceFigureOptions {
  std::string title = "Distance before falling";
  int width_px = 1000;
  int height_px = 600;
  plot::Orientation orientation = plot::Orientation::kVertical;
  plot::Whiskers whiskers = plot::Whiskers::kMinMax;
};
FigureData distance_figure(const std::vector<Evaluation>& evaluations,
                           const DistanceFigureOptions& options = {});
FigureFiles write_distance_figure(const std::vector<Evaluation>& evaluations,
                                  const std::filesystem::path& png_path,
                                  const DistanceFigureOptions& options = {});

// (b) The sensor model over the walk cycle: one panel per sensor with the mean mu_s(t) and the
// band mu_s(t) -/+ k sigma_s(t) per timestep (the anomaly gate's K = 3 by default).
// CSV columns: sensor,unit,timestep,mean,sigma,lower,upper (lower/upper as drawn).
struct SensorSeries {
  std::string name;  // "AccX"
  std::string unit;  // "m/s^2"; ASCII, the figure font has no other glyphs
  std::vector<double> mean;
  std::vector<double> sigma;  // >= 0
};
struct SensorModelFigureOptions {
  std::string title = "Sensor model over the walk cycle";
  std::string x_label = "walk cycle timestep";
  double k_sigma = 3.0;
  int width_px = 1000;
  int height_px = 0;  // 0: 600 px for one row of panels, 300 px per row beyond
};
FigureData sensor_model_figure(const std::vector<double>& timestep,
                               const std::vector<SensorSeries>& sensors,
                               const SensorModelFigureOptions& options = {});
FigureFiles write_sensor_model_figure(const std::vector<double>& timestep,
                                      const std::vector<SensorSeries>& sensors,
                                      const std::filesystem::path& png_path,
                                      const SensorModelFigureOptions& options = {});

// (c) Named series against time, in one or more panels stacked top to bottom (e.g. "stable"
// and "losing balance"). A series name has the same colour in every panel: its policy colour
// for a policy name, otherwise the fallback palette in order of first appearance.
// CSV columns: panel,series,time_s,value.
struct NamedSeries {
  std::string name;
  std::vector<double> values;
};
struct TimeSeriesPanel {
  std::string title;
  std::string y_label;  // with units: "accelerometer x (m/s^2)"
  std::vector<double> time_s;
  std::vector<NamedSeries> series;
};
struct TimeSeriesFigureOptions {
  std::string title;
  std::string x_label = "time (s)";
  bool share_y = true;   // one y range for all panels, so they compare at a glance
  bool markers = false;  // distinct markers per series as well as colours
  int marker_size_px = 5;
  std::map<std::string, plot::Color> colors;  // fixed colours by series name, in every panel
  int width_px = 1000;
  int height_px = 0;  // 0: 600 px for one panel, 330 px per panel for more
};
FigureData time_series_figure(const std::vector<TimeSeriesPanel>& panels,
                              const TimeSeriesFigureOptions& options = {});
FigureFiles write_time_series_figure(const std::vector<TimeSeriesPanel>& panels,
                                     const std::filesystem::path& png_path,
                                     const TimeSeriesFigureOptions& options = {});

// A number as the CSVs write it: the shortest text that reads back as the same double.
std::string csv_number(double value);

}  // namespace gaitcoach::reports
