#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reports/figures.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// `gaitcoach sensitivity`'s figure: the median distance before falling against the scale of
// each uncertainty source, one line per source, with error bars from the first to the third
// quartile. So that the bars of sources at the same scale do not hide each other, each
// source's points are drawn shifted sideways by a small fixed fraction of the x range (the CSV
// keeps the true scales). A dashed line marks the course end.
// CSV columns: source,scale,median_cm,q25_cm,q75_cm.

struct SensitivitySeries {
  std::string source;  // "servo"
  std::vector<double> scale;
  std::vector<double> median_cm;
  std::vector<double> q25_cm;
  std::vector<double> q75_cm;
};

struct SensitivityFigureOptions {
  std::string title = "Distance before falling, one source of uncertainty at a time";
  // The axes' title, e.g. "open-loop playback, 10 trials per point"; with one source, after
  // its name.
  std::string subtitle;
  std::optional<double> course_cm;
  int width_px = 1000;
  int height_px = 600;
};

// Throws InputError, naming the figure and the source, on no series, an empty or mismatched
// series, or a non-finite value.
FigureData sensitivity_figure(const std::vector<SensitivitySeries>& series,
                              const SensitivityFigureOptions& options = {});

}  // namespace gaitcoach::reports
