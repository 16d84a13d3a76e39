#pragma once

#include <cstddef>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "reports/uses.hpp"

namespace gaitcoach::reports::plot {

// Drawing primitives over cv::Mat for gaitcoach's reports: a Figure holds a grid of Axes; each
// Axes maps data to pixels, draws its ticks, labels and series, and keeps that mapping so
// callers (and tests) can find where a value landed. Colours are OpenCV BGR.
using Color = cv::Scalar;

// One colour per policy name, the same in every figure: open-loop, advised, closed-loop,
// sensor-joint and hand-tuned have fixed colours; any other name gets a fallback-palette colour
// picked by a stable hash of the name (FNV-1a), so it too is the same in every run and figure.
Color policy_color(std::string_view name);
bool has_policy_color(std::string_view name);  // one of the five fixed names
// The fallback palette, in order; colours distinct from the five policy colours.
Color palette_color(std::size_t index);
std::size_t palette_size();

struct Range {
  double lo = 0.0;
  double hi = 1.0;
};

// "Nice" ticks: steps of 1, 2 or 5 times a power of ten. nice_range widens [lo, hi] to the
// enclosing multiples of the smallest such step that gives at most max_ticks ticks.
struct TickRange {
  Range range;
  double step = 1.0;
};
TickRange nice_range(double lo, double hi, int max_ticks);
// The multiples of the smallest nice step that lie inside [lo, hi], at most max_ticks of them.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks);
double nice_step(double lo, double hi, int max_ticks);
// A tick label with as many decimals as the step needs ("0.25" is never a step: 0.2 or 0.5).
std::string format_tick(double value, double step);

// Data-to-pixel mapping of one Axes, in figure-image pixel coordinates (sub-pixel): column
// grows to the right, row grows downwards, so a larger y value is a smaller row.
class PixelMap {
 public:
  PixelMap() = default;
  PixelMap(cv::Rect plot_area_px, Range x, Range y);
  double col(double x) const;
  double row(double y) const;
  cv::Point pixel(double x, double y) const;  // rounded to the nearest pixel
  const cv::Rect& plot_area() const { return plot_area_; }
  const Range& x_range() const { return x_; }
  const Range& y_range() const { return y_; }

 private:
  cv::Rect plot_area_{0, 0, 1, 1};
  Range x_;
  Range y_;
};

// Sizes chosen to be readable at 100% zoom on a laptop for a ~1000x600 px figure.
struct Theme {
  int font = cv::FONT_HERSHEY_SIMPLEX;
  double tick_scale = 0.5;
  int tick_thickness = 1;
  double label_scale = 0.55;
  int label_thickness = 1;
  double title_scale = 0.6;
  int title_thickness = 2;
  double figure_title_scale = 0.7;
  int figure_title_thickness = 2;
  double legend_scale = 0.5;
  int legend_thickness = 1;
  Color text{40, 40, 40};
  Color background{255, 255, 255};
  Color grid{228, 228, 228};
  Color frame{120, 120, 120};
  int pad_px = 10;      // around every margin
  int gap_px = 6;       // between a tick and its label, a label and the next line
  int tick_len_px = 5;  // tick marks, drawn outwards
};

enum class Marker { kNone, kCircle, kPlus, kCross, kSquare, kTriangle };

// An unset colour means: the colour of an earlier series of the same name in this Axes (a band
// and its line), else policy_color(name), moved to the first unused palette colour if another
// series or box of this Axes already has it.
struct LineStyle {
  std::optional<Color> color;
  int thickness_px = 2;
  bool dashed = false;
  Marker marker = Marker::kNone;  // also a marker at every point
  int marker_size_px = 5;
};

struct MarkerStyle {
  std::optional<Color> color;
  Marker marker = Marker::kCircle;
  int size_px = 5;  // half-width of the marker
  int thickness_px = 2;
};

struct BandStyle {
  std::optional<Color> color;
  double opacity = 0.25;  // of the fill over whatever is below it
};

struct ErrorBarStyle {
  std::optional<Color> color;
  int thickness_px = 2;
  int cap_px = 6;  // half-width of the caps
  Marker marker = Marker::kCircle;
  int marker_size_px = 4;
};

// A horizontal or vertical reference line across the plot area, labelled at its end.
struct RuleStyle {
  Color color{90, 90, 90};
  int thickness_px = 2;
  bool dashed = true;
};

// Box plot statistics. Whiskers are drawn from the box to whisker_low / whisker_high with a cap;
// outliers (values beyond the whiskers) as plus signs.
struct BoxStats {
  double whisker_low = 0.0;
  double q1 = 0.0;
  double median = 0.0;
  double q3 = 0.0;
  double whisker_high = 0.0;
  std::vector<double> outliers;
};
// kMinMax: whiskers at the minimum and maximum, no outliers (the papers' figures).
// kTukey: whiskers at the most extreme values within 1.5 IQR of the box, the rest outliers.
enum class Whiskers { kMinMax, kTukey };
// Quartiles by gaitcoach::quantile (type 7), as summarize() computes them. Throws InputError on
// an empty or non-finite set, naming `what`.
BoxStats box_stats(const std::vector<double>& values, Whiskers whiskers = Whiskers::kMinMax,
                   const std::string& what = "box plot");

struct BoxGroup {
  std::string label;               // category label on the categorical axis
  std::vector<std::string> notes;  // further lines under (or beside) the label
  BoxStats stats;
  std::optional<Color> color;  // unset: policy_color(label)
};

// kVertical: categories along x (category i at x = i), values up the y axis.
// kHorizontal: categories down the y axis (category i at y = n-1-i, the first on top), values
// along x.
enum class Orientation { kVertical, kHorizontal };

struct BoxStyle {
  Orientation orientation = Orientation::kVertical;
  double width = 0.5;  // box width in category units (1 = the spacing of categories)
  int max_width_px = 120;
  double fill_opacity = 0.3;  // box fill: the group colour over the background
  int thickness_px = 2;       // box outline, whiskers and caps, in the group colour
  Color median_color{20, 20, 20};
  int median_thickness_px = 3;
  int outlier_size_px = 6;
};

// A piece of text as placed on the image: tests check that none of it leaves the image.
struct TextBox {
  std::string text;
  cv::Rect rect_px;
};

class Figure;

class Axes {
 public:
  Axes(const Axes&) = delete;
  Axes& operator=(const Axes&) = delete;

  void set_title(std::string title) { title_ = std::move(title); }
  void set_x_label(std::string label) { x_label_ = std::move(label); }  // with units: "time (s)"
  void set_y_label(std::string label) { y_label_ = std::move(label); }
  // Fixed limits; an unset side is chosen from the data (padded and widened to a nice tick).
  // Throws InputError unless finite with lo < hi.
  void set_x_limits(std::optional<double> lo, std::optional<double> hi);
  void set_y_limits(std::optional<double> lo, std::optional<double> hi);
  void set_grid(bool on) { grid_ = on; }
  // A legend is drawn only if enabled (the default) and the Axes holds two or more differently
  // named line, scatter, band or error-bar series; it sits in rows between the title and the
  // plot area, right-aligned, so it never hides data.
  void set_legend(bool on) { legend_ = on; }

  // Series. Each throws InputError naming the figure, the panel and the series when the
  // vectors are empty, of different lengths, or hold a NaN or infinite value.
  void line(std::string name, std::vector<double> x, std::vector<double> y, LineStyle style = {});
  void scatter(std::string name, std::vector<double> x, std::vector<double> y,
               MarkerStyle style = {});
  void band(std::string name, std::vector<double> x, std::vector<double> lower,
            std::vector<double> upper, BandStyle style = {});
  // Error bars from lower[i] to upper[i] (absolute values, not offsets) with a marker at y[i].
  void error_bars(std::string name, std::vector<double> x, std::vector<double> y,
                  std::vector<double> lower, std::vector<double> upper, ErrorBarStyle style = {});
  // Box plots on a categorical axis (replacing earlier boxes of this Axes); the axis shows the
  // labels, wrapped at '-', '/' and spaces, and under them the notes instead of numeric ticks.
  void boxes(std::vector<BoxGroup> groups, BoxStyle style = {});
  void hline(double y, std::string label, RuleStyle style = {});
  void vline(double x, std::string label, RuleStyle style = {});
  // A short note beside the data point (x, y), e.g. the advice given in a round: above (or
  // below) and to the right of the point, moved to stay inside the plot area. The point counts
  // toward the axis limits. Throws InputError for a non-finite point or an empty text.
  void annotate(double x, double y, std::string text, std::optional<Color> color = {},
                bool below = false);

  bool empty() const;
  const std::string& title() const { return title_; }
  // The colour a series was given (explicit or automatic). Throws std::out_of_range.
  Color color_of(const std::string& series_name) const;
  const BoxStyle& box_style() const { return box_style_; }
  const std::vector<BoxGroup>& box_groups() const { return box_groups_; }

  // Valid after Figure::render() (std::logic_error before).
  const PixelMap& map() const;
  const std::vector<double>& x_ticks() const { return x_ticks_; }
  const std::vector<double>& y_ticks() const { return y_ticks_; }
  const std::optional<cv::Rect>& legend_rect() const { return legend_rect_; }
  const std::vector<TextBox>& texts() const { return texts_; }

 private:
  friend class Figure;
  enum class Kind { kLine, kScatter, kBand, kErrorBars };
  struct Series {
    Kind kind = Kind::kLine;
    std::string name;
    std::vector<double> x, y, lower, upper;
    Color color;
    int thickness_px = 2;
    bool dashed = false;
    Marker marker = Marker::kNone;
    int marker_size_px = 5;
    double opacity = 1.0;
    int cap_px = 0;
  };
  struct Rule {
    bool horizontal = true;
    double value = 0.0;
    std::string label;
    RuleStyle style;
  };
  struct Note {
    double x = 0.0, y = 0.0;
    std::string text;
    std::optional<Color> color;
    bool below = false;
  };
  Axes(const std::string* figure_title, const Theme* theme)
      : figure_title_(figure_title), theme_(theme) {}
  std::string where(const std::string& series) const;
  void check_series(const std::string& name, std::initializer_list<const std::vector<double>*> v,
                    std::initializer_list<const char*> names) const;
  Color auto_color(const std::string& name, const std::optional<Color>& explicit_color) const;
  // Drawing a panel, step by step (plot.cpp): the layout first, then the drawing on it.
  struct Layout;
  void render(cv::Mat& canvas, const cv::Rect& cell);
  void measure_data(Layout& l) const;
  void place_title_and_legend(Layout& l) const;
  void wrap_category_labels(Layout& l) const;
  void place_plot_area(Layout& l);
  void draw_data(cv::Mat& canvas, const Layout& l) const;
  void draw_rule_labels(cv::Mat& canvas, const Layout& l);
  void draw_notes(cv::Mat& canvas, const Layout& l);
  void draw_ticks(cv::Mat& canvas, const Layout& l);
  void draw_category_labels(cv::Mat& canvas, const Layout& l);
  void draw_axis_labels_and_title(cv::Mat& canvas, const Layout& l);
  void draw_legend(cv::Mat& canvas, const Layout& l);

  const std::string* figure_title_;
  const Theme* theme_;
  std::string title_, x_label_, y_label_;
  std::optional<double> x_lo_, x_hi_, y_lo_, y_hi_;
  bool grid_ = true;
  bool legend_ = true;
  std::vector<Series> series_;
  std::vector<Rule> rules_;
  std::vector<Note> notes_;
  std::vector<BoxGroup> box_groups_;
  std::vector<Color> box_colors_;
  BoxStyle box_style_;

  bool rendered_ = false;
  PixelMap map_;
  std::vector<double> x_ticks_, y_ticks_;
  std::optional<cv::Rect> legend_rect_;
  std::vector<TextBox> texts_;
};

// A white canvas with an optional title and a rows x cols grid of Axes (row-major), drawn
// anti-aliased with FONT_HERSHEY_SIMPLEX. Empty Axes (no series, boxes or rules) are left blank.
class Figure {
 public:
  // Throws InputError for a size below 200x150 px or an empty grid.
  explicit Figure(std::string title, int width_px = 1000, int height_px = 600, int rows = 1,
                  int cols = 1, Theme theme = {});
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  Figure(Figure&&) = delete;

  Axes& axes(int index = 0);
  Axes& axes(int row, int col);
  const Axes& axes(int index = 0) const;
  int axes_count() const { return static_cast<int>(axes_.size()); }
  const std::string& title() const { return title_; }
  const Theme& theme() const { return theme_; }

  // Lays out every Axes (margins measured with cv::getTextSize so no text is clipped) and
  // draws it; returns a CV_8UC3 image of width_px x height_px. Throws InputError when a panel
  // is too small to leave a plot area after its labels.
  cv::Mat render();
  // Every piece of text placed by the last render(), the figure's and all Axes'.
  std::vector<TextBox> texts() const;

 private:
  std::string title_;
  int width_px_, height_px_, rows_, cols_;
  Theme theme_;
  std::vector<std::unique_ptr<Axes>> axes_;
  std::vector<TextBox> texts_;
};

}  // namespace gaitcoach::reports::plot
