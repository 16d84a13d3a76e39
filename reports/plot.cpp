#include "reports/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "reports/results.hpp"
#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/fnv1a.hpp"

namespace gaitcoach::reports::plot {
namespace {

// Okabe-Ito colours: distinguishable with the common colour-vision deficiencies.
struct NamedColor {
  std::string_view name;
  Color color;
};
const std::array<NamedColor, 5> kPolicyColors{{
    {"open-loop", Color(0, 94, 213)},      // vermillion
    {"advised", Color(0, 159, 230)},       // orange
    {"closed-loop", Color(178, 114, 0)},   // blue
    {"sensor-joint", Color(115, 158, 0)},  // bluish green
    {"hand-tuned", Color(167, 121, 204)},  // reddish purple
}};
const std::array<Color, 8> kFallbackPalette{{
    Color(150, 60, 40),    // navy
    Color(60, 30, 170),    // crimson
    Color(120, 120, 0),    // teal
    Color(75, 86, 140),    // brown
    Color(233, 180, 86),   // sky blue
    Color(160, 40, 200),   // magenta
    Color(20, 150, 150),   // olive
    Color(110, 110, 110),  // grey
}};

// Sub-pixel drawing: OpenCV takes fixed-point coordinates with this many fractional bits.
constexpr int kShift = 4;
constexpr double kFixed = 16.0;
cv::Point subpixel(const cv::Point2d& p) {
  return {cvRound(p.x * kFixed), cvRound(p.y * kFixed)};
}

struct Extent {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void add(const std::vector<double>& v) {
    for (double x : v) add(x);
  }
  bool empty() const { return lo > hi; }
};

struct Text {
  int width = 0;
  int ascent = 0;   // above the baseline, as getTextSize reports it
  int descent = 0;  // below the baseline
  int height() const { return ascent + descent; }
};

Text measure(const std::string& s, int font, double scale, int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, font, scale, thickness, &baseline);
  // getTextSize's box is tight to the cap line; measured Hershey ink (parentheses, the apex of
  // "A", the stroke thickness) reaches up to thickness + 2*scale px above it and one px below
  // the baseline, and put_text shifts by one px so the left stroke is not cut.
  return {size.width + 2, size.height + thickness + static_cast<int>(std::ceil(2.0 * scale)),
          baseline + 1};
}

// The largest scale not above `scale` (down to 85% of it, still readable) at which `s` fits
// `max_width`; beyond that the text is shortened with "..", so it is never clipped by the image.
std::string fit(const std::string& s, int font, double& scale, int thickness, int max_width) {
  const double min_scale = scale * 0.85;
  auto fits = [&](const std::string& t) {
    return measure(t, font, scale, thickness).width <= max_width;
  };
  while (!fits(s) && scale > min_scale) scale *= 0.95;
  if (fits(s)) return s;
  for (std::size_t n = s.size(); n-- > 1;) {
    const std::string shortened = s.substr(0, n) + "..";
    if (fits(shortened)) return shortened;
  }
  return "..";
}

// Breaks text after '-', '/' and spaces into lines no wider than max_width where it can; a
// piece wider than that on its own is left for fit() to shorten.
std::vector<std::string> wrap(const std::string& s, int font, double scale, int thickness,
                              int max_width) {
  auto trim = [](std::string t) {
    while (!t.empty() && t.back() == ' ') t.pop_back();
    while (!t.empty() && t.front() == ' ') t.erase(0, 1);
    return t;
  };
  std::vector<std::string> pieces;
  std::string piece;
  for (char c : s) {
    piece += c;
    if (c == '-' || c == '/' || c == ' ') {
      pieces.push_back(piece);
      piece.clear();
    }
  }
  if (!piece.empty()) pieces.push_back(piece);
  std::vector<std::string> lines;
  std::string line;
  for (const auto& p : pieces) {
    const std::string longer = line + p;
    if (!trim(line).empty() && measure(trim(longer), font, scale, thickness).width > max_width) {
      lines.push_back(trim(line));
      line = p;
    } else {
      line = longer;
    }
  }
  if (!trim(line).empty() || lines.empty()) lines.push_back(trim(line));
  return lines;
}

bool same_color(const Color& a, const Color& b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

long first_multiple(double lo, double step) {
  return std::lround(std::ceil(lo / step - 1e-9));
}
long last_multiple(double hi, double step) {
  return std::lround(std::floor(hi / step + 1e-9));
}

std::vector<double> multiples(double lo, double hi, double step) {
  std::vector<double> out;
  for (long k = first_multiple(lo, step); k <= last_multiple(hi, step); ++k) {
    const double v = static_cast<double>(k) * step;
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return out;
}

// The nice steps from a tenth of the raw step upwards: 1, 2, 5, 10, 20, 50, ...
template <typename Accept>
double first_nice_step(double lo, double hi, int max_ticks, Accept accept) {
  const double span = hi - lo;
  const double raw = span / std::max(1, max_ticks - 1);
  double magnitude = std::pow(10.0, std::floor(std::log10(raw)) - 1.0);
  constexpr std::array<double, 3> kMantissas{1.0, 2.0, 5.0};
  for (int guard = 0; guard < 40; ++guard, magnitude *= 10.0) {
    for (double m : kMantissas) {
      if (accept(m * magnitude)) return m * magnitude;
    }
  }
  return span;
}

// [lo, hi] widened outwards to multiples of a nice step, on the sides that are not fixed.
TickRange widen(double lo, double hi, bool widen_lo, bool widen_hi, int max_ticks) {
  TickRange out;
  out.step = first_nice_step(lo, hi, max_ticks, [&](double step) {
    const double a = widen_lo ? std::floor(lo / step + 1e-9) * step : lo;
    const double b = widen_hi ? std::ceil(hi / step - 1e-9) * step : hi;
    return static_cast<int>(multiples(a, b, step).size()) <= max_ticks;
  });
  out.range.lo = widen_lo ? std::floor(lo / out.step + 1e-9) * out.step : lo;
  out.range.hi = widen_hi ? std::ceil(hi / out.step - 1e-9) * out.step : hi;
  return out;
}

void draw_polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const Color& color,
                   int thickness, bool dashed) {
  if (pts.empty()) return;
  if (pts.size() == 1) {
    cv::circle(img, subpixel(pts[0]), static_cast<int>(thickness * kFixed / 2), color, cv::FILLED,
               cv::LINE_AA, kShift);
    return;
  }
  if (!dashed) {
    std::vector<cv::Point> p;
    for (const auto& q : pts) p.push_back(subpixel(q));
    cv::polylines(img, p, false, color, thickness, cv::LINE_AA, kShift);
    return;
  }
  // The dash pattern continues across vertices so a dashed curve looks evenly dashed.
  const double on = 8.0 + 2.0 * thickness;
  const double off = 5.0 + 1.5 * thickness;
  double phase = 0.0;  // distance into the current on+off period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1];
    const cv::Point2d d = pts[i] - a;
    const double len = std::hypot(d.x, d.y);
    double s = 0.0;
    while (s < len) {
      const bool drawing = phase < on;
      const double step = std::min(len - s, drawing ? on - phase : on + off - phase);
      if (drawing && step > 0.0) {
        cv::line(img, subpixel(a + d * (s / len)), subpixel(a + d * ((s + step) / len)), color,
                 thickness, cv::LINE_AA, kShift);
      }
      s += step;
      phase += step;
      if (phase >= on + off) phase = 0.0;
    }
  }
}

void draw_marker(cv::Mat& img, const cv::Point2d& c, Marker marker, int size, const Color& color,
                 int thickness) {
  const double r = size;
  switch (marker) {
    case Marker::kNone:
      return;
    case Marker::kCircle:
      cv::circle(img, subpixel(c), cvRound(r * kFixed), color, cv::FILLED, cv::LINE_AA, kShift);
      return;
    case Marker::kPlus:
      cv::line(img, subpixel(c + cv::Point2d(-r, 0)), subpixel(c + cv::Point2d(r, 0)), color,
               thickness, cv::LINE_AA, kShift);
      cv::line(img, subpixel(c + cv::Point2d(0, -r)), subpixel(c + cv::Point2d(0, r)), color,
               thickness, cv::LINE_AA, kShift);
      return;
    case Marker::kCross:
      cv::line(img, subpixel(c + cv::Point2d(-r, -r)), subpixel(c + cv::Point2d(r, r)), color,
               thickness, cv::LINE_AA, kShift);
      cv::line(img, subpixel(c + cv::Point2d(-r, r)), subpixel(c + cv::Point2d(r, -r)), color,
               thickness, cv::LINE_AA, kShift);
      return;
    case Marker::kSquare:
      cv::rectangle(img, subpixel(c + cv::Point2d(-r, -r)), subpixel(c + cv::Point2d(r, r)), color,
                    thickness, cv::LINE_AA, kShift);
      return;
    case Marker::kTriangle: {
      const std::vector<cv::Point> p{subpixel(c + cv::Point2d(0, -r * 1.15)),
                                     subpixel(c + cv::Point2d(r, r * 0.85)),
                                     subpixel(c + cv::Point2d(-r, r * 0.85))};
      cv::polylines(img, p, true, color, thickness, cv::LINE_AA, kShift);
      return;
    }
  }
}

// Blends `draw` (applied to a copy of the region) over the region with the given opacity.
template <typename Draw>
void translucent(cv::Mat& img, const cv::Rect& region, double opacity, Draw draw) {
  const cv::Rect r = region & cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat roi = img(r);
  cv::Mat overlay = roi.clone();
  draw(overlay, cv::Point2d(r.x, r.y));
  cv::addWeighted(overlay, opacity, roi, 1.0 - opacity, 0.0, roi);
}

cv::Rect bounding(const std::vector<cv::Point2d>& pts, int grow) {
  double x0 = pts[0].x, x1 = pts[0].x, y0 = pts[0].y, y1 = pts[0].y;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return cv::Rect(
      cv::Point(static_cast<int>(std::floor(x0)) - grow, static_cast<int>(std::floor(y0)) - grow),
      cv::Point(static_cast<int>(std::ceil(x1)) + grow + 1,
                static_cast<int>(std::ceil(y1)) + grow + 1));
}

// Writes text with its baseline-left corner at `org` and records where it went.
void put_text(cv::Mat& img, std::vector<TextBox>& texts, const std::string& s, cv::Point org,
              int font, double scale, int thickness, const Color& color) {
  const Text m = measure(s, font, scale, thickness);
  cv::putText(img, s, org + cv::Point(1, 0), font, scale, color, thickness, cv::LINE_AA);
  texts.push_back({s, cv::Rect(org.x, org.y - m.ascent, m.width, m.height())});
}

// Text turned 90 degrees counter-clockwise (reading upwards), centred on `center`.
void put_text_upwards(cv::Mat& img, std::vector<TextBox>& texts, const std::string& s,
                      cv::Point center, int font, double scale, int thickness, const Color& color,
                      const Color& background) {
  const Text m = measure(s, font, scale, thickness);
  cv::Mat flat(m.height(), m.width, img.type(), background);
  cv::putText(flat, s, cv::Point(1, m.ascent), font, scale, color, thickness, cv::LINE_AA);
  cv::Mat upright;
  cv::rotate(flat, upright, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect where(center.x - upright.cols / 2, center.y - upright.rows / 2, upright.cols,
                       upright.rows);
  const cv::Rect visible = where & cv::Rect(0, 0, img.cols, img.rows);
  upright(cv::Rect(visible.tl() - where.tl(), visible.size())).copyTo(img(visible));
  texts.push_back({s, where});
}

}  // namespace

Color policy_color(std::string_view name) {
  for (const auto& p : kPolicyColors) {
    if (p.name == name) return p.color;
  }
  return kFallbackPalette[fnv1a(name, kFnv1aOffsetBasis) % kFallbackPalette.size()];
}

bool has_policy_color(std::string_view name) {
  return std::any_of(kPolicyColors.begin(), kPolicyColors.end(),
                     [&](const NamedColor& p) { return p.name == name; });
}

Color palette_color(std::size_t index) {
  return kFallbackPalette[index % kFallbackPalette.size()];
}
std::size_t palette_size() {
  return kFallbackPalette.size();
}

TickRange nice_range(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw InputError("tick range needs finite bounds with lo < hi");
  }
  return widen(lo, hi, true, true, std::max(2, max_ticks));
}

double nice_step(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw InputError("tick step needs finite bounds with lo < hi");
  }
  max_ticks = std::max(2, max_ticks);
  return first_nice_step(lo, hi, max_ticks, [&](double step) {
    return static_cast<int>(multiples(lo, hi, step).size()) <= max_ticks;
  });
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  return multiples(lo, hi, nice_step(lo, hi, max_ticks));
}

std::string format_tick(double value, double step) {
  int decimals = 0;
  if (step > 0.0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (std::abs(value) < step * 1e-9) value = 0.0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

PixelMap::PixelMap(cv::Rect plot_area_px, Range x, Range y)
    : plot_area_(plot_area_px), x_(x), y_(y) {}

double PixelMap::col(double x) const {
  return plot_area_.x + (x - x_.lo) / (x_.hi - x_.lo) * (plot_area_.width - 1);
}

double PixelMap::row(double y) const {
  return plot_area_.y + (y_.hi - y) / (y_.hi - y_.lo) * (plot_area_.height - 1);
}

cv::Point PixelMap::pixel(double x, double y) const {
  return {cvRound(col(x)), cvRound(row(y))};
}

BoxStats box_stats(const std::vector<double>& values, Whiskers whiskers, const std::string& what) {
  if (values.empty()) throw InputError(what + ": no values for a box plot");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError(what + ": value " + std::to_string(i) + " is not a finite number");
    }
  }
  BoxStats s;
  s.q1 = quantile(values, 0.25);
  s.median = quantile(values, 0.5);
  s.q3 = quantile(values, 0.75);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.whisker_low = *lo;
  s.whisker_high = *hi;
  if (whiskers == Whiskers::kTukey) {
    const double fence_lo = s.q1 - 1.5 * (s.q3 - s.q1);
    const double fence_hi = s.q3 + 1.5 * (s.q3 - s.q1);
    s.whisker_low = s.q1;
    s.whisker_high = s.q3;
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    for (double v : sorted) {
      if (v < fence_lo || v > fence_hi) {
        s.outliers.push_back(v);
      } else {
        s.whisker_low = std::min(s.whisker_low, v);
        s.whisker_high = std::max(s.whisker_high, v);
      }
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Axes: series

std::string Axes::where(const std::string& series) const {
  std::string w = figure_title_->empty() ? "figure" : "figure '" + *figure_title_ + "'";
  if (!title_.empty()) w += ", panel '" + title_ + "'";
  if (!series.empty()) w += ", series '" + series + "'";
  return w;
}

void Axes::check_series(const std::string& name,
                        std::initializer_list<const std::vector<double>*> vectors,
                        std::initializer_list<const char*> names) const {
  const auto* first = *vectors.begin();
  const char* first_name = *names.begin();
  if (first->empty()) throw InputError(where(name) + ": no points to plot");
  auto n = names.begin();
  for (const auto* v : vectors) {
    if (v->size() != first->size()) {
      throw InputError(where(name) + ": " + first_name + " has " + std::to_string(first->size()) +
                       " values but " + *n + " has " + std::to_string(v->size()));
    }
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!std::isfinite((*v)[i])) {
        throw InputError(where(name) + ": " + *n + " value " + std::to_string(i) +
                         " is not a finite number");
      }
    }
    ++n;
  }
}

Color Axes::auto_color(const std::string& name, const std::optional<Color>& explicit_color) const {
  if (explicit_color) return *explicit_color;
  auto taken = [&](const Color& c) {
    for (const auto& s : series_) {
      if (s.name != name && same_color(s.color, c)) return true;
    }
    for (const auto& c2 : box_colors_) {
      if (same_color(c2, c)) return true;
    }
    return false;
  };
  // A series of the same name (a band and its mean line) shares the colour.
  for (const auto& s : series_) {
    if (s.name == name) return s.color;
  }
  const Color preferred = policy_color(name);
  if (!taken(preferred)) return preferred;
  for (std::size_t i = 0; i < palette_size(); ++i) {
    if (!taken(palette_color(i))) return palette_color(i);
  }
  return preferred;
}

void Axes::set_x_limits(std::optional<double> lo, std::optional<double> hi) {
  if ((lo && !std::isfinite(*lo)) || (hi && !std::isfinite(*hi)) || (lo && hi && !(*lo < *hi))) {
    throw InputError(where("") + ": x limits must be finite with lower < upper");
  }
  x_lo_ = lo;
  x_hi_ = hi;
}

void Axes::set_y_limits(std::optional<double> lo, std::optional<double> hi) {
  if ((lo && !std::isfinite(*lo)) || (hi && !std::isfinite(*hi)) || (lo && hi && !(*lo < *hi))) {
    throw InputError(where("") + ": y limits must be finite with lower < upper");
  }
  y_lo_ = lo;
  y_hi_ = hi;
}

void Axes::line(std::string name, std::vector<double> x, std::vector<double> y, LineStyle style) {
  check_series(name, {&x, &y}, {"x", "y"});
  Series s;
  s.kind = Kind::kLine;
  s.color = auto_color(name, style.color);
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.thickness_px = std::max(1, style.thickness_px);
  s.dashed = style.dashed;
  s.marker = style.marker;
  s.marker_size_px = std::max(1, style.marker_size_px);
  series_.push_back(std::move(s));
}

void Axes::scatter(std::string name, std::vector<double> x, std::vector<double> y,
                   MarkerStyle style) {
  check_series(name, {&x, &y}, {"x", "y"});
  Series s;
  s.kind = Kind::kScatter;
  s.color = auto_color(name, style.color);
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.thickness_px = std::max(1, style.thickness_px);
  s.marker = style.marker;
  s.marker_size_px = std::max(1, style.size_px);
  series_.push_back(std::move(s));
}

void Axes::band(std::string name, std::vector<double> x, std::vector<double> lower,
                std::vector<double> upper, BandStyle style) {
  check_series(name, {&x, &lower, &upper}, {"x", "lower", "upper"});
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (lower[i] > upper[i]) {
      throw InputError(where(name) + ": lower bound above upper bound at index " +
                       std::to_string(i));
    }
  }
  Series s;
  s.kind = Kind::kBand;
  s.color = auto_color(name, style.color);
  s.name = std::move(name);
  s.x = std::move(x);
  s.lower = std::move(lower);
  s.upper = std::move(upper);
  s.opacity = std::clamp(style.opacity, 0.0, 1.0);
  series_.push_back(std::move(s));
}

void Axes::error_bars(std::string name, std::vector<double> x, std::vector<double> y,
                      std::vector<double> lower, std::vector<double> upper, ErrorBarStyle style) {
  check_series(name, {&x, &y, &lower, &upper}, {"x", "y", "lower", "upper"});
  Series s;
  s.kind = Kind::kErrorBars;
  s.color = auto_color(name, style.color);
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.lower = std::move(lower);
  s.upper = std::move(upper);
  s.thickness_px = std::max(1, style.thickness_px);
  s.cap_px = std::max(0, style.cap_px);
  s.marker = style.marker;
  s.marker_size_px = std::max(1, style.marker_size_px);
  series_.push_back(std::move(s));
}

void Axes::boxes(std::vector<BoxGroup> groups, BoxStyle style) {
  if (groups.empty()) throw InputError(where("") + ": no boxes to plot");
  std::vector<Color> colors;
  for (const auto& g : groups) {
    const auto& s = g.stats;
    std::vector<double> v{s.whisker_low, s.q1, s.median, s.q3, s.whisker_high};
    v.insert(v.end(), s.outliers.begin(), s.outliers.end());
    for (double x : v) {
      if (!std::isfinite(x)) throw InputError(where(g.label) + ": a box statistic is not finite");
    }
    if (!(s.whisker_low <= s.q1 && s.q1 <= s.median && s.median <= s.q3 &&
          s.q3 <= s.whisker_high)) {
      throw InputError(where(g.label) +
                       ": box statistics must be ordered whisker_low <= q1 <= median <= q3 <= "
                       "whisker_high");
    }
    colors.push_back(g.color ? *g.color : policy_color(g.label));
  }
  style.thickness_px = std::max(1, style.thickness_px);
  style.median_thickness_px = std::max(1, style.median_thickness_px);
  style.outlier_size_px = std::max(1, style.outlier_size_px);
  style.width = std::clamp(style.width, 0.05, 1.0);
  box_groups_ = std::move(groups);
  box_colors_ = std::move(colors);
  box_style_ = style;
}

void Axes::hline(double y, std::string label, RuleStyle style) {
  if (!std::isfinite(y)) throw InputError(where(label) + ": the line's value is not finite");
  style.thickness_px = std::max(1, style.thickness_px);
  rules_.push_back({true, y, std::move(label), style});
}

void Axes::vline(double x, std::string label, RuleStyle style) {
  if (!std::isfinite(x)) throw InputError(where(label) + ": the line's value is not finite");
  style.thickness_px = std::max(1, style.thickness_px);
  rules_.push_back({false, x, std::move(label), style});
}

void Axes::annotate(double x, double y, std::string text, std::optional<Color> color, bool below) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    throw InputError(where(text) + ": the note's point is not finite");
  }
  if (text.empty()) throw InputError(where("") + ": a note without text");
  notes_.push_back({x, y, std::move(text), color, below});
}

bool Axes::empty() const {
  return series_.empty() && rules_.empty() && box_groups_.empty() && notes_.empty();
}

Color Axes::color_of(const std::string& series_name) const {
  for (const auto& s : series_) {
    if (s.name == series_name) return s.color;
  }
  for (std::size_t i = 0; i < box_groups_.size(); ++i) {
    if (box_groups_[i].label == series_name) return box_colors_[i];
  }
  throw std::out_of_range("no series named '" + series_name + "'");
}

const PixelMap& Axes::map() const {
  if (!rendered_) throw std::logic_error("Axes::map() before Figure::render()");
  return map_;
}

// ---------------------------------------------------------------------------------------------
// Axes: layout and drawing

namespace {

// Resolves one numeric axis from explicit limits and the data. A value axis is padded and widened
// to whole ticks; an x axis of lines (time, timesteps) spans exactly the data, so the curves use
// the full width, padded only when `pad` (markers).
Range resolve_axis(const Extent& e, std::optional<double> lo_fixed, std::optional<double> hi_fixed,
                   bool value_axis, bool pad, int max_ticks, std::vector<double>& ticks,
                   double& step) {
  double lo = e.empty() ? 0.0 : e.lo;
  double hi = e.empty() ? 1.0 : e.hi;
  if (lo_fixed) lo = *lo_fixed;
  if (hi_fixed) hi = *hi_fixed;
  if (lo_fixed && !hi_fixed) hi = std::max(hi, lo);
  if (hi_fixed && !lo_fixed) lo = std::min(lo, hi);
  if (!(lo < hi)) {
    const double d = lo != 0.0 ? std::abs(lo) * 0.1 : 1.0;
    if (!lo_fixed) lo -= d;
    if (!hi_fixed) hi += d;
    if (!(lo < hi)) hi = lo + d;
  }
  if (value_axis || pad) {
    const double span = hi - lo;
    if (!lo_fixed) lo -= 0.04 * span;
    if (!hi_fixed) hi += 0.04 * span;
  }
  const TickRange tr = widen(lo, hi, value_axis && !lo_fixed, value_axis && !hi_fixed, max_ticks);
  step = tr.step;
  ticks = multiples(tr.range.lo, tr.range.hi, tr.step);
  return tr.range;
}

constexpr int kSwatchW = 28, kSwatchGap = 8, kItemGap = 22;

}  // namespace

// Where render() puts everything of one panel in its cell, worked out step by step before
// anything is drawn: the data's extents, the title and legend on top, the category labels, the
// margins and ticks around the plot area.
struct Axes::Layout {
  cv::Rect cell;
  bool has_boxes = false;
  bool cat_x = false;  // categories along x (vertical boxes)
  bool cat_y = false;  // categories along y (horizontal boxes)
  int n_cat = 0;

  Extent ex, ey;
  bool only_points = true;  // no line or band: the x axis is padded like a value axis
  bool markers = false;     // markers at the ends of a line: the x axis is padded

  int tick_h = 0;
  int line_h = 0;  // a line of category label or note

  std::string title;  // fitted to the cell
  double title_scale = 0.0;
  int top = 0;

  struct LegendItem {
    const Series* series;
    std::string name;
    double scale;
    int width;
  };
  std::vector<std::vector<LegendItem>> legend_rows;
  int legend_row_h = 0;
  int legend_top = 0;

  int cat_max_w = 0;
  std::vector<std::vector<std::string>> cat_text;  // each category's label lines, then notes
  std::vector<std::size_t> cat_label_lines;        // how many of them are the label's
  int cat_lines = 1;

  Range xr, yr;
  std::vector<std::string> x_labels, y_labels;
  int plot_w = 0, plot_h = 0;
  cv::Rect area;
};

void Axes::render(cv::Mat& canvas, const cv::Rect& cell) {
  texts_.clear();
  legend_rect_.reset();
  x_ticks_.clear();
  y_ticks_.clear();

  Layout l;
  l.cell = cell;
  measure_data(l);
  place_title_and_legend(l);
  wrap_category_labels(l);
  place_plot_area(l);
  map_ = PixelMap(l.area, l.xr, l.yr);
  rendered_ = true;

  draw_data(canvas, l);
  draw_rule_labels(canvas, l);
  draw_notes(canvas, l);
  draw_ticks(canvas, l);
  draw_category_labels(canvas, l);
  draw_axis_labels_and_title(canvas, l);
  draw_legend(canvas, l);
}

// The data's extents per axis, and what kind of axes the panel has.
void Axes::measure_data(Layout& l) const {
  l.has_boxes = !box_groups_.empty();
  l.cat_x = l.has_boxes && box_style_.orientation == Orientation::kVertical;
  l.cat_y = l.has_boxes && box_style_.orientation == Orientation::kHorizontal;
  l.n_cat = static_cast<int>(box_groups_.size());
  for (const auto& s : series_) {
    l.ex.add(s.x);
    l.ey.add(s.y);
    l.ey.add(s.lower);
    l.ey.add(s.upper);
    if (s.kind == Kind::kLine || s.kind == Kind::kBand) l.only_points = false;
    if (s.marker != Marker::kNone) l.markers = true;
  }
  Extent& values = l.cat_y ? l.ex : l.ey;
  for (const auto& g : box_groups_) {
    values.add(g.stats.whisker_low);
    values.add(g.stats.whisker_high);
    values.add(g.stats.outliers);
  }
  for (const auto& r : rules_) (r.horizontal ? l.ey : l.ex).add(r.value);
  for (const auto& n : notes_) {
    l.ex.add(n.x);
    l.ey.add(n.y);
  }
}

// Top: the panel title, then the legend in rows of entries between the title and the plot,
// where they never hide data.
void Axes::place_title_and_legend(Layout& l) const {
  const Theme& th = *theme_;
  const cv::Rect& cell = l.cell;
  const Text tick_m = measure("0123456789.-", th.font, th.tick_scale, th.tick_thickness);
  l.tick_h = tick_m.height();
  l.line_h = l.tick_h + 2;

  l.title_scale = th.title_scale;
  l.title = title_;
  l.top = th.pad_px;
  if (!l.title.empty()) {
    l.title = fit(l.title, th.font, l.title_scale, th.title_thickness, cell.width - 2 * th.pad_px);
    l.top += measure(l.title, th.font, l.title_scale, th.title_thickness).height() + th.gap_px;
  }

  l.legend_row_h = measure("Ag", th.font, th.legend_scale, th.legend_thickness).height() + 4;
  l.legend_top = cell.y + l.top;
  std::vector<const Series*> entries;
  for (const auto& s : series_) {
    if (s.name.empty()) continue;
    const bool seen = std::any_of(entries.begin(), entries.end(), [&](const Series* e) {
      return e->name == s.name && e->kind == s.kind;
    });
    if (!seen) entries.push_back(&s);
  }
  if (legend_ && entries.size() >= 2) {
    const int max_w = cell.width - 2 * th.pad_px;
    int row_w = 0;
    l.legend_rows.emplace_back();
    for (const auto* e : entries) {
      double scale = th.legend_scale;
      std::string name =
          fit(e->name, th.font, scale, th.legend_thickness, max_w - kSwatchW - kSwatchGap);
      const int w =
          kSwatchW + kSwatchGap + measure(name, th.font, scale, th.legend_thickness).width;
      if (!l.legend_rows.back().empty() && row_w + kItemGap + w > max_w) {
        l.legend_rows.emplace_back();
        row_w = 0;
      }
      row_w += (row_w ? kItemGap : 0) + w;
      l.legend_rows.back().push_back({e, std::move(name), scale, w});
    }
    l.top += static_cast<int>(l.legend_rows.size()) * l.legend_row_h + th.gap_px;
  }
  l.top = std::max(l.top, th.pad_px + l.tick_h / 2 + 1);
}

// Category labels, wrapped to the width a category gets (estimated before the margins are
// known: the plot takes about 90% of the cell), then their notes in grey.
void Axes::wrap_category_labels(Layout& l) const {
  const Theme& th = *theme_;
  l.cat_max_w = l.cat_x ? static_cast<int>(0.9 * l.cell.width / std::max(1, l.n_cat)) - 8
                        : static_cast<int>(0.35 * l.cell.width);
  for (const auto& g : box_groups_) {
    auto lines = wrap(g.label, th.font, th.tick_scale, th.tick_thickness, l.cat_max_w);
    l.cat_label_lines.push_back(lines.size());
    for (const auto& note : g.notes) {
      const auto more = wrap(note, th.font, th.tick_scale, th.tick_thickness, l.cat_max_w);
      lines.insert(lines.end(), more.begin(), more.end());
    }
    l.cat_lines = std::max(l.cat_lines, static_cast<int>(lines.size()));
    l.cat_text.push_back(std::move(lines));
  }
}

// The margins and the ticks: bottom (x tick or category labels, the x label), left (the y label,
// y tick or category labels), then right and the x ticks, which depend on each other through
// the plot width. Throws InputError when no plot area is left.
void Axes::place_plot_area(Layout& l) {
  const Theme& th = *theme_;
  const cv::Rect& cell = l.cell;
  const Text xlabel_m = measure(x_label_, th.font, th.label_scale, th.label_thickness);
  const Text ylabel_m = measure(y_label_, th.font, th.label_scale, th.label_thickness);
  int bottom =
      th.pad_px + th.tick_len_px + th.gap_px + (l.cat_x ? l.cat_lines * l.line_h : l.tick_h);
  if (!x_label_.empty()) bottom += th.gap_px + xlabel_m.height();

  l.plot_h = cell.height - l.top - bottom;

  l.yr = Range{-0.5, l.n_cat - 0.5};
  double y_step = 1.0;
  int y_label_w = 0;
  if (l.cat_y) {
    for (const auto& lines : l.cat_text) {
      for (const auto& text : lines) {
        y_label_w = std::max(
            y_label_w,
            std::min(l.cat_max_w, measure(text, th.font, th.tick_scale, th.tick_thickness).width));
      }
    }
  } else {
    const int max_ticks = std::clamp(l.plot_h / 35 + 1, 3, 11);
    l.yr = resolve_axis(l.ey, y_lo_, y_hi_, true, true, max_ticks, y_ticks_, y_step);
    for (double t : y_ticks_) {
      l.y_labels.push_back(format_tick(t, y_step));
      y_label_w = std::max(
          y_label_w, measure(l.y_labels.back(), th.font, th.tick_scale, th.tick_thickness).width);
    }
  }
  int left = th.pad_px + y_label_w + th.gap_px + th.tick_len_px;
  if (!y_label_.empty()) left += ylabel_m.height() + th.gap_px;

  // The last x tick label is centred on the plot's right edge and must not leave the cell.
  int right = th.pad_px;
  l.xr = Range{-0.5, l.n_cat - 0.5};
  double x_step = 1.0;
  const double cell_right = cell.x + cell.width;
  for (int iteration = 0; iteration < 4 && !l.cat_x; ++iteration) {
    const int plot_w = cell.width - left - right;
    int max_ticks = std::clamp(plot_w / 90, 3, 11);
    for (;; --max_ticks) {
      // Markers at the ends of a line would be cut in half by the plot's edge.
      l.xr = resolve_axis(l.ex, x_lo_, x_hi_, l.cat_y || l.only_points, l.markers, max_ticks,
                          x_ticks_, x_step);
      l.x_labels.clear();
      int widest = 0;
      for (double t : x_ticks_) {
        l.x_labels.push_back(format_tick(t, x_step));
        widest = std::max(
            widest, measure(l.x_labels.back(), th.font, th.tick_scale, th.tick_thickness).width);
      }
      const double spacing_px = x_step / (l.xr.hi - l.xr.lo) * plot_w;
      if (spacing_px >= widest + 12 || max_ticks <= 2) break;
    }
    const PixelMap trial(cv::Rect(cell.x + left, cell.y + l.top, plot_w, l.plot_h), l.xr, l.yr);
    int need_right = th.pad_px, need_left = left;
    if (!x_ticks_.empty()) {
      const int w_last =
          measure(l.x_labels.back(), th.font, th.tick_scale, th.tick_thickness).width;
      const double overhang =
          trial.col(x_ticks_.back()) + w_last / 2.0 + 2 - (cell_right - th.pad_px / 2.0);
      need_right = std::max(right, right + static_cast<int>(std::ceil(overhang)));
      const int w_first =
          measure(l.x_labels.front(), th.font, th.tick_scale, th.tick_thickness).width;
      const double underhang = cell.x + 2 - (trial.col(x_ticks_.front()) - w_first / 2.0);
      need_left = std::max(left, left + static_cast<int>(std::ceil(underhang)));
    }
    if (need_right == right && need_left == left) break;
    right = need_right;
    left = need_left;
  }

  l.plot_w = cell.width - left - right;
  if (l.plot_w < 20 || l.plot_h < 20) {
    throw InputError(where("") + ": the panel is too small for its labels (" +
                     std::to_string(cell.width) + "x" + std::to_string(cell.height) + " px)");
  }
  l.area = cv::Rect(cell.x + left, cell.y + l.top, l.plot_w, l.plot_h);
}

// Grid, bands, rules, boxes and series, drawn into the plot area only (whatever lies beyond
// fixed limits is clipped), then the frame.
void Axes::draw_data(cv::Mat& canvas, const Layout& l) const {
  const Theme& th = *theme_;
  const PixelMap& m = map_;
  const cv::Rect& area = l.area;
  const int plot_w = l.plot_w, plot_h = l.plot_h, n_cat = l.n_cat;
  const bool cat_x = l.cat_x;
  cv::Mat roi = canvas(area);
  const cv::Point2d origin(area.x, area.y);
  auto at = [&](double x, double y) { return cv::Point2d(m.col(x), m.row(y)) - origin; };
  auto box_at = [&](double category, double value) {
    return cat_x ? at(category, value) : at(value, n_cat - 1 - category);
  };

  if (grid_) {
    for (double t : y_ticks_) {
      const int r = cvRound(m.row(t)) - area.y;
      cv::line(roi, {0, r}, {plot_w - 1, r}, th.grid, 1);
    }
    for (double t : x_ticks_) {
      const int c = cvRound(m.col(t)) - area.x;
      cv::line(roi, {c, 0}, {c, plot_h - 1}, th.grid, 1);
    }
  }

  for (const auto& s : series_) {
    if (s.kind != Kind::kBand) continue;
    std::vector<cv::Point2d> poly;
    for (std::size_t i = 0; i < s.x.size(); ++i) poly.push_back(at(s.x[i], s.upper[i]));
    for (std::size_t i = s.x.size(); i-- > 0;) poly.push_back(at(s.x[i], s.lower[i]));
    translucent(roi, bounding(poly, 2), s.opacity, [&](cv::Mat& img, cv::Point2d o) {
      std::vector<cv::Point> p;
      for (const auto& q : poly) p.push_back(subpixel(q - o));
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{p}, s.color, cv::LINE_AA, kShift);
    });
  }

  for (const auto& r : rules_) {
    const std::vector<cv::Point2d> pts =
        r.horizontal ? std::vector<cv::Point2d>{{0.0, m.row(r.value) - origin.y},
                                                {plot_w - 1.0, m.row(r.value) - origin.y}}
                     : std::vector<cv::Point2d>{{m.col(r.value) - origin.x, 0.0},
                                                {m.col(r.value) - origin.x, plot_h - 1.0}};
    draw_polyline(roi, pts, r.style.color, r.style.thickness_px, r.style.dashed);
  }

  // Boxes: translucent fill, outline, whiskers with caps, median, outliers as plus signs.
  if (l.has_boxes) {
    const BoxStyle& bs = box_style_;
    const double category_px = (cat_x ? plot_w : plot_h) / static_cast<double>(n_cat);
    const double half_px =
        std::min(bs.width * category_px, static_cast<double>(bs.max_width_px)) / 2.0;
    const double cap_px = half_px / 2.0;
    for (int i = 0; i < n_cat; ++i) {
      const auto& st = box_groups_[i].stats;
      const Color& c = box_colors_[i];
      // Across: the offset perpendicular to the value axis.
      auto across = [&](double value, double offset_px) {
        cv::Point2d p = box_at(i, value);
        (cat_x ? p.x : p.y) += offset_px;
        return p;
      };
      const std::vector<cv::Point2d> box{across(st.q1, -half_px), across(st.q3, -half_px),
                                         across(st.q3, half_px), across(st.q1, half_px)};
      translucent(roi, bounding(box, 2), bs.fill_opacity, [&](cv::Mat& img, cv::Point2d o) {
        std::vector<cv::Point> p;
        for (const auto& q : box) p.push_back(subpixel(q - o));
        cv::fillConvexPoly(img, p, c, cv::LINE_AA, kShift);
      });
      draw_polyline(roi, {across(st.q3, 0), across(st.whisker_high, 0)}, c, bs.thickness_px, false);
      draw_polyline(roi, {across(st.q1, 0), across(st.whisker_low, 0)}, c, bs.thickness_px, false);
      draw_polyline(roi, {across(st.whisker_high, -cap_px), across(st.whisker_high, cap_px)}, c,
                    bs.thickness_px, false);
      draw_polyline(roi, {across(st.whisker_low, -cap_px), across(st.whisker_low, cap_px)}, c,
                    bs.thickness_px, false);
      std::vector<cv::Point2d> outline = box;
      outline.push_back(box.front());
      draw_polyline(roi, outline, c, bs.thickness_px, false);
      draw_polyline(roi, {across(st.median, -half_px), across(st.median, half_px)}, bs.median_color,
                    bs.median_thickness_px, false);
      for (double v : st.outliers)
        draw_marker(roi, across(v, 0), Marker::kPlus, bs.outlier_size_px, c, 2);
    }
  }

  for (const auto& s : series_) {
    switch (s.kind) {
      case Kind::kBand:
        break;
      case Kind::kLine: {
        std::vector<cv::Point2d> pts;
        for (std::size_t i = 0; i < s.x.size(); ++i) pts.push_back(at(s.x[i], s.y[i]));
        draw_polyline(roi, pts, s.color, s.thickness_px, s.dashed);
        for (const auto& p : pts) draw_marker(roi, p, s.marker, s.marker_size_px, s.color, 2);
        break;
      }
      case Kind::kScatter:
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          draw_marker(roi, at(s.x[i], s.y[i]), s.marker, s.marker_size_px, s.color, s.thickness_px);
        }
        break;
      case Kind::kErrorBars:
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          const cv::Point2d lo = at(s.x[i], s.lower[i]);
          const cv::Point2d hi = at(s.x[i], s.upper[i]);
          draw_polyline(roi, {lo, hi}, s.color, s.thickness_px, false);
          draw_polyline(roi, {lo - cv::Point2d(s.cap_px, 0), lo + cv::Point2d(s.cap_px, 0)},
                        s.color, s.thickness_px, false);
          draw_polyline(roi, {hi - cv::Point2d(s.cap_px, 0), hi + cv::Point2d(s.cap_px, 0)},
                        s.color, s.thickness_px, false);
          draw_marker(roi, at(s.x[i], s.y[i]), s.marker, s.marker_size_px, s.color, s.thickness_px);
        }
        break;
    }
  }

  cv::rectangle(canvas, area, th.frame, 1);
}

// Rule labels, inside the plot area at the line's far end.
void Axes::draw_rule_labels(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const PixelMap& m = map_;
  const cv::Rect& area = l.area;
  for (const auto& r : rules_) {
    const Range& along = r.horizontal ? l.yr : l.xr;
    if (r.label.empty() || r.value < along.lo || r.value > along.hi) continue;
    double scale = th.tick_scale;
    const std::string label = fit(r.label, th.font, scale, th.tick_thickness, l.plot_w / 2);
    const Text t = measure(label, th.font, scale, th.tick_thickness);
    cv::Point org;
    if (r.horizontal) {
      const int row = cvRound(m.row(r.value));
      org.x = area.x + l.plot_w - th.gap_px - t.width;
      org.y = row - r.style.thickness_px - 2 - t.descent;
      if (org.y - t.ascent < area.y + 1) org.y = row + r.style.thickness_px + 2 + t.ascent;
    } else {
      const int col = cvRound(m.col(r.value));
      org.x = col + r.style.thickness_px + th.gap_px;
      if (org.x + t.width > area.x + l.plot_w - 1)
        org.x = col - r.style.thickness_px - th.gap_px - t.width;
      org.y = area.y + th.gap_px + t.ascent;
    }
    put_text(canvas, texts_, label, org, th.font, scale, th.tick_thickness, r.style.color);
  }
}

// Notes: above and right of their point, kept inside the plot area.
void Axes::draw_notes(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const cv::Rect& area = l.area;
  const int plot_w = l.plot_w, plot_h = l.plot_h;
  for (const auto& n : notes_) {
    double scale = th.tick_scale;
    const std::string s = fit(n.text, th.font, scale, th.tick_thickness, plot_w - 4);
    const Text t = measure(s, th.font, scale, th.tick_thickness);
    const cv::Point p = map_.pixel(n.x, n.y);
    cv::Point org(p.x + th.gap_px,
                  n.below ? p.y + th.gap_px + t.ascent : p.y - th.gap_px - t.descent);
    if (org.x + t.width > area.x + plot_w - 2) org.x = p.x - th.gap_px - t.width;
    org.x = std::clamp(org.x, area.x + 2, std::max(area.x + 2, area.x + plot_w - 2 - t.width));
    org.y = std::clamp(org.y, area.y + 2 + t.ascent, area.y + plot_h - 2 - t.descent);
    put_text(canvas, texts_, s, org, th.font, scale, th.tick_thickness,
             n.color ? *n.color : th.text);
  }
}

// The numeric ticks and their labels.
void Axes::draw_ticks(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const PixelMap& m = map_;
  const cv::Rect& area = l.area;
  const int tick_top = area.y + l.plot_h - 1;
  for (std::size_t i = 0; i < y_ticks_.size(); ++i) {
    const int r = cvRound(m.row(y_ticks_[i]));
    cv::line(canvas, {area.x - th.tick_len_px, r}, {area.x - 1, r}, th.frame, 1);
    const Text t = measure(l.y_labels[i], th.font, th.tick_scale, th.tick_thickness);
    put_text(canvas, texts_, l.y_labels[i],
             {area.x - th.tick_len_px - th.gap_px - t.width, r + (t.ascent - t.descent) / 2},
             th.font, th.tick_scale, th.tick_thickness, th.text);
  }
  for (std::size_t i = 0; i < x_ticks_.size(); ++i) {
    const int c = cvRound(m.col(x_ticks_[i]));
    cv::line(canvas, {c, tick_top + 1}, {c, tick_top + th.tick_len_px}, th.frame, 1);
    const Text t = measure(l.x_labels[i], th.font, th.tick_scale, th.tick_thickness);
    put_text(canvas, texts_, l.x_labels[i],
             {c - t.width / 2, tick_top + th.tick_len_px + th.gap_px + t.ascent}, th.font,
             th.tick_scale, th.tick_thickness, th.text);
  }
}

// The categories' ticks, labels and notes, under the plot (vertical boxes) or left of it.
void Axes::draw_category_labels(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const PixelMap& m = map_;
  const cv::Rect& area = l.area;
  const int n_cat = l.n_cat, line_h = l.line_h;
  const int tick_top = area.y + l.plot_h - 1;
  if (l.cat_x) {
    const int max_w = static_cast<int>(l.plot_w / static_cast<double>(n_cat)) - 6;
    for (int i = 0; i < n_cat; ++i) {
      const int c = cvRound(m.col(i));
      cv::line(canvas, {c, tick_top + 1}, {c, tick_top + th.tick_len_px}, th.frame, 1);
      const auto& lines = l.cat_text[static_cast<std::size_t>(i)];
      int y = tick_top + th.tick_len_px + th.gap_px;
      for (std::size_t k = 0; k < lines.size(); ++k) {
        double scale = th.tick_scale;
        const std::string s = fit(lines[k], th.font, scale, th.tick_thickness, max_w);
        const Text t = measure(s, th.font, scale, th.tick_thickness);
        put_text(canvas, texts_, s, {c - t.width / 2, y + t.ascent}, th.font, scale,
                 th.tick_thickness,
                 k < l.cat_label_lines[static_cast<std::size_t>(i)] ? th.text : th.frame);
        y += line_h;
      }
    }
  }
  if (l.cat_y) {
    for (int i = 0; i < n_cat; ++i) {
      const int r = cvRound(m.row(n_cat - 1 - i));
      cv::line(canvas, {area.x - th.tick_len_px, r}, {area.x - 1, r}, th.frame, 1);
      const auto& lines = l.cat_text[static_cast<std::size_t>(i)];
      int y = r - static_cast<int>(lines.size()) * line_h / 2;
      for (std::size_t k = 0; k < lines.size(); ++k) {
        double scale = th.tick_scale;
        const std::string s = fit(lines[k], th.font, scale, th.tick_thickness, l.cat_max_w);
        const Text t = measure(s, th.font, scale, th.tick_thickness);
        put_text(canvas, texts_, s, {area.x - th.tick_len_px - th.gap_px - t.width, y + t.ascent},
                 th.font, scale, th.tick_thickness,
                 k < l.cat_label_lines[static_cast<std::size_t>(i)] ? th.text : th.frame);
        y += line_h;
      }
    }
  }
}

// The x label under the plot, the y label up its left side, the title over it.
void Axes::draw_axis_labels_and_title(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const cv::Rect& cell = l.cell;
  const cv::Rect& area = l.area;
  if (!x_label_.empty()) {
    double scale = th.label_scale;
    const std::string s =
        fit(x_label_, th.font, scale, th.label_thickness, cell.width - 2 * th.pad_px);
    const Text t = measure(s, th.font, scale, th.label_thickness);
    const int x = std::clamp(area.x + l.plot_w / 2 - t.width / 2, cell.x + th.pad_px,
                             cell.x + cell.width - th.pad_px - t.width);
    put_text(canvas, texts_, s, {x, cell.y + cell.height - th.pad_px - t.descent}, th.font, scale,
             th.label_thickness, th.text);
  }
  if (!y_label_.empty()) {
    double scale = th.label_scale;
    const std::string s =
        fit(y_label_, th.font, scale, th.label_thickness, cell.height - 2 * th.pad_px);
    const Text t = measure(s, th.font, scale, th.label_thickness);
    const int cy = std::clamp(area.y + l.plot_h / 2, cell.y + th.pad_px + t.width / 2 + 1,
                              cell.y + cell.height - th.pad_px - t.width / 2 - 1);
    put_text_upwards(canvas, texts_, s, {cell.x + th.pad_px + t.height() / 2, cy}, th.font, scale,
                     th.label_thickness, th.text, th.background);
  }
  if (!l.title.empty()) {
    const Text t = measure(l.title, th.font, l.title_scale, th.title_thickness);
    const int x = std::clamp(area.x + l.plot_w / 2 - t.width / 2, cell.x + th.pad_px,
                             cell.x + cell.width - th.pad_px - t.width);
    put_text(canvas, texts_, l.title, {x, cell.y + th.pad_px + t.ascent}, th.font, l.title_scale,
             th.title_thickness, th.text);
  }
}

// Legend rows, right-aligned over the plot.
void Axes::draw_legend(cv::Mat& canvas, const Layout& l) {
  const Theme& th = *theme_;
  const int legend_row_h = l.legend_row_h;
  for (std::size_t k = 0; k < l.legend_rows.size(); ++k) {
    int row_w = 0;
    for (const auto& item : l.legend_rows[k]) row_w += (row_w ? kItemGap : 0) + item.width;
    int x = std::max(l.cell.x + th.pad_px, l.area.x + l.plot_w - row_w);
    const int cy = l.legend_top + static_cast<int>(k) * legend_row_h + legend_row_h / 2;
    for (const auto& item : l.legend_rows[k]) {
      const Series& e = *item.series;
      const cv::Point2d a(x, cy), b(x + kSwatchW, cy);
      const cv::Point2d c = (a + b) * 0.5;
      switch (e.kind) {
        case Kind::kLine:
          draw_polyline(canvas, {a, b}, e.color, e.thickness_px, e.dashed);
          draw_marker(canvas, c, e.marker, e.marker_size_px, e.color, 2);
          break;
        case Kind::kScatter:
          draw_marker(canvas, c, e.marker, e.marker_size_px, e.color, e.thickness_px);
          break;
        case Kind::kBand: {
          const cv::Rect swatch(cv::Point(x, cy - legend_row_h / 2 + 2),
                                cv::Point(x + kSwatchW, cy + legend_row_h / 2 - 1));
          translucent(canvas, swatch, std::max(e.opacity, 0.3),
                      [&](cv::Mat& img, cv::Point2d) { img.setTo(e.color); });
          break;
        }
        case Kind::kErrorBars:
          draw_polyline(canvas,
                        {c - cv::Point2d(0, legend_row_h / 2.0 - 2),
                         c + cv::Point2d(0, legend_row_h / 2.0 - 2)},
                        e.color, e.thickness_px, false);
          draw_marker(canvas, c, e.marker, e.marker_size_px, e.color, e.thickness_px);
          break;
      }
      const Text t = measure(item.name, th.font, item.scale, th.legend_thickness);
      put_text(canvas, texts_, item.name,
               {x + kSwatchW + kSwatchGap, cy + (t.ascent - t.descent) / 2}, th.font, item.scale,
               th.legend_thickness, th.text);
      const cv::Rect r(x, cy - legend_row_h / 2, item.width, legend_row_h);
      legend_rect_ = legend_rect_ ? (*legend_rect_ | r) : r;
      x += item.width + kItemGap;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Figure

Figure::Figure(std::string title, int width_px, int height_px, int rows, int cols, Theme theme)
    : title_(std::move(title)),
      width_px_(width_px),
      height_px_(height_px),
      rows_(rows),
      cols_(cols),
      theme_(theme) {
  if (width_px < 200 || height_px < 150) {
    throw InputError("figure '" + title_ + "': size " + std::to_string(width_px) + "x" +
                     std::to_string(height_px) + " px is below the 200x150 px minimum");
  }
  if (rows < 1 || cols < 1) {
    throw InputError("figure '" + title_ + "': a grid of " + std::to_string(rows) + "x" +
                     std::to_string(cols) + " panels holds none");
  }
  for (int i = 0; i < rows * cols; ++i)
    axes_.push_back(std::unique_ptr<Axes>(new Axes(&title_, &theme_)));
}

Axes& Figure::axes(int index) {
  return *axes_.at(static_cast<std::size_t>(index));
}
const Axes& Figure::axes(int index) const {
  return *axes_.at(static_cast<std::size_t>(index));
}
Axes& Figure::axes(int row, int col) {
  if (row < 0 || row >= rows_ || col < 0 || col >= cols_) throw std::out_of_range("no such panel");
  return axes(row * cols_ + col);
}

cv::Mat Figure::render() {
  const Theme& th = theme_;
  cv::Mat canvas(height_px_, width_px_, CV_8UC3, th.background);
  texts_.clear();
  int y0 = 0;
  if (!title_.empty()) {
    double scale = th.figure_title_scale;
    const std::string s =
        fit(title_, th.font, scale, th.figure_title_thickness, width_px_ - 2 * th.pad_px);
    const Text t = measure(s, th.font, scale, th.figure_title_thickness);
    put_text(canvas, texts_, s, {(width_px_ - t.width) / 2, th.pad_px + t.ascent}, th.font, scale,
             th.figure_title_thickness, th.text);
    y0 = th.pad_px + t.height();
  }
  const int cell_w = width_px_ / cols_;
  const int cell_h = (height_px_ - y0) / rows_;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      Axes& a = axes(r, c);
      if (a.empty()) continue;
      const int w = c == cols_ - 1 ? width_px_ - c * cell_w : cell_w;
      const int h = r == rows_ - 1 ? height_px_ - y0 - r * cell_h : cell_h;
      a.render(canvas, cv::Rect(c * cell_w, y0 + r * cell_h, w, h));
    }
  }
  return canvas;
}

std::vector<TextBox> Figure::texts() const {
  std::vector<TextBox> all = texts_;
  for (const auto& a : axes_) all.insert(all.end(), a->texts().begin(), a->texts().end());
  return all;
}

}  // namespace gaitcoach::reports::plot
