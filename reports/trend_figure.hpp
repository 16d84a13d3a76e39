#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reports/figures.hpp"
#include "reports/history.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// A cell's trend over the nights: median distance before falling (top panel) and the share of
// trials that finished the course (bottom panel) per run, oldest first at run 1, with marked
// runs (the baseline, the run compared with) as labelled vertical lines and square markers.
// CSV columns: run,run_id,run_time,git_commit,trials,median_cm,finish_rate,marks (labels of the
// run's marks separated by ';').

struct TrendMark {
  std::int64_t run_id = 0;  // must be one of the points' run ids
  std::string label;        // "baseline"
};

struct TrendFigureOptions {
  std::string title = "Trend";
  std::optional<double> course_cm;  // draws the course end in the distance panel
  int width_px = 1000;
  int height_px = 700;
};

// Throws InputError, naming the figure, on no points, a non-finite median or finish rate, a
// finish rate outside [0, 1], or a mark on a run that is not among the points.
FigureData trend_figure(const std::vector<TrendPoint>& points, const std::vector<TrendMark>& marks,
                        const TrendFigureOptions& options = {});
FigureFiles write_trend_figure(const std::vector<TrendPoint>& points,
                               const std::vector<TrendMark>& marks,
                               const std::filesystem::path& png_path,
                               const TrendFigureOptions& options = {});

}  // namespace gaitcoach::reports
