#include "reports/run_figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::reports {
namespace {

std::string where_of(const std::string& title) {
  return title.empty() ? "figure" : "figure '" + title + "'";
}

void check_series(const std::string& where, const std::string& series, const std::vector<double>& v,
                  std::size_t n) {
  const std::string w = where + ", series '" + series + "'";
  if (v.size() != n) {
    throw InputError(w + ": " + std::to_string(v.size()) + " values but " + std::to_string(n) +
                     " expected");
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(w + ": value " + std::to_string(i) + " is not a finite number");
    }
  }
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Four cycle quarters in viridis: ordered, and apart from every policy colour.
const std::array<plot::Color, 4> kQuarterColors{{
    plot::Color(84, 1, 68),     // purple
    plot::Color(139, 82, 59),   // blue
    plot::Color(140, 145, 33),  // teal
    plot::Color(98, 201, 94),   // green
}};

}  // namespace

FigureData joint_tracking_figure(const JointTrace& trace, const std::string& title) {
  const std::string where = where_of(title);
  if (trace.time_s.empty()) throw InputError(where + ": no samples of " + trace.joint);
  const std::size_t n = trace.time_s.size();
  check_series(where, "time_s", trace.time_s, n);
  check_series(where, "command", trace.command_rad, n);
  check_series(where, "actual", trace.actual_rad, n);
  std::vector<double> error(n);
  for (std::size_t i = 0; i < n; ++i) error[i] = trace.actual_rad[i] - trace.command_rad[i];

  TimeSeriesPanel follow;
  follow.title = "command and actual trajectory";
  follow.y_label = trace.joint + " angle (rad)";
  follow.time_s = trace.time_s;
  follow.series = {{"command", trace.command_rad}, {"actual", trace.actual_rad}};
  TimeSeriesPanel err;
  err.title = "tracking error";
  err.y_label = "actual - command (rad)";
  err.time_s = trace.time_s;
  err.series = {{"actual - command", error}};
  TimeSeriesFigureOptions options;
  options.title = title;
  options.share_y = false;
  options.markers = true;
  options.marker_size_px = 3;
  options.height_px = 720;
  options.colors = {{"command", plot::Color(150, 60, 40)},
                    {"actual", plot::Color(60, 30, 170)},
                    {"actual - command", plot::Color(90, 90, 90)}};
  return time_series_figure({follow, err}, options);
}

FigureData accelerometer_figure(const std::vector<AccelerometerTrace>& traces,
                                const std::string& title) {
  const std::string where = where_of(title);
  if (traces.empty()) throw InputError(where + ": no accelerometer traces");
  std::vector<TimeSeriesPanel> panels;
  for (const auto& t : traces) {
    const std::string w = where + ", panel '" + t.title + "'";
    if (t.time_s.empty()) throw InputError(w + ": no samples");
    TimeSeriesPanel p;
    p.title = t.title;
    p.y_label = "acceleration (m/s^2)";
    p.time_s = t.time_s;
    p.series = {{"AccX", t.acc_x_mps2}, {"AccY", t.acc_y_mps2}};
    panels.push_back(std::move(p));
  }
  TimeSeriesFigureOptions options;
  options.title = title;
  options.share_y = true;  // the loss of balance shows as the wider swing
  options.colors = {{"AccX", plot::Color(150, 60, 40)}, {"AccY", plot::Color(20, 150, 150)}};
  return time_series_figure(panels, options);
}

FigureData hip_roll_figure(const HipRollCycles& c, const std::string& title) {
  const std::string where = where_of(title);
  if (c.initial_timestep.empty() || c.advised_timestep.empty()) {
    throw InputError(where + ": a cycle without timesteps");
  }
  check_series(where, "initial LHipRoll", c.initial_left_rad, c.initial_timestep.size());
  check_series(where, "initial RHipRoll", c.initial_right_rad, c.initial_timestep.size());
  check_series(where, "advised LHipRoll", c.advised_left_rad, c.advised_timestep.size());
  check_series(where, "advised RHipRoll", c.advised_right_rad, c.advised_timestep.size());

  // The two cycles may differ in length; each is drawn over its own timesteps.
  FigureData data{std::make_unique<plot::Figure>(title, 1000, 660, 2, 1), ""};
  std::string csv = "panel,series,time_s,value\n";
  const plot::Color initial_color = plot::policy_color("open-loop");
  const plot::Color advised_color = plot::policy_color("advised");
  double lo = 1e300, hi = -1e300;
  for (const auto* v :
       {&c.initial_left_rad, &c.initial_right_rad, &c.advised_left_rad, &c.advised_right_rad}) {
    for (double x : *v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  if (!(lo < hi)) {
    lo -= 0.01;
    hi += 0.01;
  }
  const plot::TickRange shared = plot::nice_range(lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo), 7);
  const std::array<std::string, 2> joints{"LHipRoll", "RHipRoll"};
  const std::array<const std::vector<double>*, 2> initial{&c.initial_left_rad,
                                                          &c.initial_right_rad};
  const std::array<const std::vector<double>*, 2> advised{&c.advised_left_rad,
                                                          &c.advised_right_rad};
  for (int i = 0; i < 2; ++i) {
    plot::Axes& ax = data.figure->axes(i);
    ax.set_title(joints[i] + " command over the walk cycle");
    ax.set_x_label("walk cycle timestep");
    ax.set_y_label(joints[i] + " (rad)");
    ax.set_y_limits(shared.range.lo, shared.range.hi);
    plot::LineStyle a;
    a.color = initial_color;
    a.marker = plot::Marker::kCircle;
    a.marker_size_px = 3;
    ax.line("initial", c.initial_timestep, *initial[i], a);
    plot::LineStyle b;
    b.color = advised_color;
    b.marker = plot::Marker::kTriangle;
    b.marker_size_px = 4;
    ax.line("advised", c.advised_timestep, *advised[i], b);
    for (std::size_t k = 0; k < c.initial_timestep.size(); ++k) {
      csv += joints[i] + ",initial," + csv_number(c.initial_timestep[k]) + "," +
             csv_number((*initial[i])[k]) + "\n";
    }
    for (std::size_t k = 0; k < c.advised_timestep.size(); ++k) {
      csv += joints[i] + ",advised," + csv_number(c.advised_timestep[k]) + "," +
             csv_number((*advised[i])[k]) + "\n";
    }
  }
  data.csv = std::move(csv);
  return data;
}

FigureData demonstration_figure(const DemonstrationPoints& p, const std::string& title,
                                std::size_t max_points) {
  const std::string where = where_of(title);
  const std::size_t n = p.t.size();
  if (n == 0) throw InputError(where + ": no demonstration points");
  if (p.T < 1) throw InputError(where + ": the walk cycle's length T must be at least 1");
  check_series(where, "t", p.t, n);
  check_series(where, "acc_x_mps2", p.acc_x_mps2, n);
  check_series(where, "acc_y_mps2", p.acc_y_mps2, n);
  check_series(where, "left_x_mm", p.left_x_mm, n);
  check_series(where, "left_y_mm", p.left_y_mm, n);
  check_series(where, "right_x_mm", p.right_x_mm, n);
  check_series(where, "right_y_mm", p.right_y_mm, n);
  const std::size_t stride =
      max_points > 0 ? std::max<std::size_t>(1, (n + max_points - 1) / max_points) : 1;

  struct Panel {
    std::string name;
    std::string sensor;
    const std::vector<double>* x;
    const std::vector<double>* y;
  };
  const std::array<Panel, 4> panels{{
      {"left foot X correction", "AccX", &p.acc_x_mps2, &p.left_x_mm},
      {"left foot Y correction", "AccY", &p.acc_y_mps2, &p.left_y_mm},
      {"right foot X correction", "AccX", &p.acc_x_mps2, &p.right_x_mm},
      {"right foot Y correction", "AccY", &p.acc_y_mps2, &p.right_y_mm},
  }};
  FigureData data{std::make_unique<plot::Figure>(title, 1100, 820, 2, 2), ""};
  std::string csv = "panel,sensor_mps2,correction_mm,t,cycle_quarter\n";
  for (int k = 0; k < 4; ++k) {
    const Panel& panel = panels[static_cast<std::size_t>(k)];
    std::array<std::vector<double>, 4> xs, ys;
    for (std::size_t i = 0; i < n; i += stride) {
      const int q = std::clamp(static_cast<int>(4.0 * p.t[i] / p.T), 0, 3);
      xs[static_cast<std::size_t>(q)].push_back((*panel.x)[i]);
      ys[static_cast<std::size_t>(q)].push_back((*panel.y)[i]);
      csv += csv_text(panel.name) + "," + csv_number((*panel.x)[i]) + "," +
             csv_number((*panel.y)[i]) + "," + csv_number(p.t[i]) + "," + std::to_string(q + 1) +
             "\n";
    }
    plot::Axes& ax = data.figure->axes(k);
    ax.set_title(panel.name);
    ax.set_x_label("smoothed " + panel.sensor + " (m/s^2)");
    ax.set_y_label("correction (mm)");
    for (std::size_t q = 0; q < 4; ++q) {
      if (xs[q].empty()) continue;
      plot::MarkerStyle m;
      m.color = kQuarterColors[q];
      m.size_px = 2;
      const char* names[] = {"cycle 0-25%", "cycle 25-50%", "cycle 50-75%", "cycle 75-100%"};
      ax.scatter(names[q], xs[q], ys[q], m);
    }
  }
  data.csv = std::move(csv);
  return data;
}

FigureData advice_rounds_figure(const std::vector<AdviceRoundPoint>& rounds,
                                const std::string& title, double course_cm) {
  const std::string where = where_of(title);
  if (rounds.empty()) throw InputError(where + ": no advice rounds");
  std::vector<double> kept_x, kept_y, rejected_x, rejected_y;
  std::string csv = "round,operator,value,unit,median_cm,kept\n";
  for (const auto& r : rounds) {
    const std::string w = where + ", round " + std::to_string(r.round);
    if (!std::isfinite(r.median_cm)) throw InputError(w + ": the median distance is not finite");
    if (!std::isfinite(r.value)) throw InputError(w + ": the advice value is not finite");
    (r.kept ? kept_x : rejected_x).push_back(r.round);
    (r.kept ? kept_y : rejected_y).push_back(r.median_cm);
    csv += std::to_string(r.round) + "," + csv_text(r.op) + "," + csv_number(r.value) + "," +
           csv_text(r.unit) + "," + csv_number(r.median_cm) + "," + (r.kept ? "1" : "0") + "\n";
  }
  FigureData data{std::make_unique<plot::Figure>(title, 1000, 560), std::move(csv)};
  plot::Axes& ax = data.figure->axes();
  ax.set_x_label("advice round");
  ax.set_y_label("median distance before falling (cm)");
  ax.set_y_limits(0.0, std::nullopt);
  const plot::Color kept_color = plot::policy_color("advised");
  // The walk's progress: the best distance so far among kept rounds.
  if (!kept_x.empty()) {
    plot::LineStyle line;
    line.color = kept_color;
    line.marker = plot::Marker::kCircle;
    line.marker_size_px = 6;
    ax.line("kept", kept_x, kept_y, line);
  }
  if (!rejected_x.empty()) {
    plot::MarkerStyle m;
    m.color = plot::Color(90, 90, 90);
    m.marker = plot::Marker::kCross;
    m.size_px = 7;
    ax.scatter("rejected", rejected_x, rejected_y, m);
  }
  for (const auto& r : rounds) {
    const std::string text =
        r.op.empty() ? "initial"
                     : r.op + " " + short_number(r.value) + (r.unit.empty() ? "" : " " + r.unit);
    // Rejected advice below its cross, clear of the line through the kept rounds.
    ax.annotate(r.round, r.median_cm, text, std::nullopt, !r.kept);
  }
  if (course_cm > 0.0 && std::isfinite(course_cm)) ax.hline(course_cm, "course end");
  int lo_round = rounds.front().round, hi_round = rounds.front().round;
  for (const auto& r : rounds) {
    lo_round = std::min(lo_round, r.round);
    hi_round = std::max(hi_round, r.round);
  }
  ax.set_x_limits(lo_round - 0.5, hi_round + 0.5 + 0.15 * (hi_round - lo_round + 1));
  return data;
}

FigureData torso_path_figure(const std::string& policy, const std::vector<TorsoPath>& paths,
                             double course_cm, const std::string& title) {
  const std::string where = where_of(title);
  if (paths.empty()) throw InputError(where + ": no trials");
  if (!std::isfinite(course_cm) || course_cm <= 0.0) {
    throw InputError(where + ": the course length is not a positive finite number");
  }
  FigureData data{std::make_unique<plot::Figure>(title, 1000, 560), ""};
  plot::Axes& ax = data.figure->axes();
  ax.set_x_label("forward along the course (cm)");
  ax.set_y_label("lateral, left positive (cm)");
  std::string csv = "trial,seed,time_s,x_cm,y_cm,end,fell\n";
  std::vector<double> fall_x, fall_y, end_x, end_y;
  plot::LineStyle line;
  line.color = plot::policy_color(policy);
  line.thickness_px = 2;
  for (const auto& t : paths) {
    const std::string series = "trial " + std::to_string(t.index);
    if (t.time_s.empty()) throw InputError(where + ", series '" + series + "': no samples");
    check_series(where, series + " time_s", t.time_s, t.time_s.size());
    check_series(where, series + " x_cm", t.x_cm, t.time_s.size());
    check_series(where, series + " y_cm", t.y_cm, t.time_s.size());
    ax.line("torso path", t.x_cm, t.y_cm, line);
    const std::size_t last = t.x_cm.size() - 1;
    (t.fell ? fall_x : end_x).push_back(t.x_cm[last]);
    (t.fell ? fall_y : end_y).push_back(t.y_cm[last]);
    for (std::size_t i = 0; i <= last; ++i) {
      csv += std::to_string(t.index) + "," + std::to_string(t.seed) + "," +
             csv_number(t.time_s[i]) + "," + csv_number(t.x_cm[i]) + "," + csv_number(t.y_cm[i]) +
             "," + (i == last ? "1" : "0") + "," + (t.fell ? "1" : "0") + "\n";
    }
  }
  if (!fall_x.empty()) {
    plot::MarkerStyle m;
    m.color = plot::Color(30, 30, 30);
    m.marker = plot::Marker::kCross;
    m.size_px = 7;
    m.thickness_px = 2;
    ax.scatter("fall point", fall_x, fall_y, m);
  }
  if (!end_x.empty()) {
    plot::MarkerStyle m;
    m.color = plot::Color(30, 30, 30);
    m.marker = plot::Marker::kCircle;
    m.size_px = 5;
    ax.scatter("walked to the end", end_x, end_y, m);
  }
  for (const auto& t : paths) {
    if (t.fell) ax.annotate(t.x_cm.back(), t.y_cm.back(), std::to_string(t.index));
  }
  ax.vline(course_cm, "course end");
  double x_lo = 0.0;
  for (const auto& t : paths)
    x_lo = std::min(x_lo, *std::min_element(t.x_cm.begin(), t.x_cm.end()));
  ax.set_x_limits(x_lo - 0.02 * course_cm, std::nullopt);
  data.csv = std::move(csv);
  return data;
}

}  // namespace gaitcoach::reports
