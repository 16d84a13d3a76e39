#include "sim/height_field.hpp"
#include "sim/uses.hpp"

#include <algorithm>
#include <cmath>

namespace gaitcoach::sim {
namespace {

std::vector<double> gaussian_kernel(double sigma_cells) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_cells)));
  std::vector<double> k(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) {
    const double w = std::exp(-0.5 * (i / sigma_cells) * (i / sigma_cells));
    k[static_cast<std::size_t>(i + radius)] = w;
    sum += w;
  }
  for (double& w : k) w /= sum;
  return k;
}

}  // namespace

HeightField HeightField::generate(const UnevenFloorConfig& config, const FloorAreaConfig& area,
                                  double amplitude_m, std::mt19937_64& rng) {
  HeightField f;
  f.spacing_m_ = config.grid_m;
  f.x0_m_ = area.x_min_m;
  f.y0_m_ = -area.half_width_m;
  f.columns_ = static_cast<int>(std::ceil((area.x_max_m - area.x_min_m) / config.grid_m)) + 1;
  f.rows_ = static_cast<int>(std::ceil(2.0 * area.half_width_m / config.grid_m)) + 1;

  // Noise on a grid padded by the kernel's radius, so that the edges are as smooth as the middle.
  const std::vector<double> kernel =
      gaussian_kernel(0.5 * config.correlation_length_m / config.grid_m);
  const int radius = static_cast<int>(kernel.size() / 2);
  const int pw = f.columns_ + 2 * radius;
  const int ph = f.rows_ + 2 * radius;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> noise(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph));
  for (double& v : noise) v = gauss(rng);

  // Separable blur: along x into `rows_blurred` (padded rows, unpadded columns), then along y.
  auto idx = [](int c, int r, int width) {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(c);
  };
  std::vector<double> along_x(static_cast<std::size_t>(f.columns_) * static_cast<std::size_t>(ph));
  for (int r = 0; r < ph; ++r) {
    for (int c = 0; c < f.columns_; ++c) {
      double s = 0.0;
      for (int k = 0; k <= 2 * radius; ++k)
        s += kernel[static_cast<std::size_t>(k)] * noise[idx(c + k, r, pw)];
      along_x[idx(c, r, f.columns_)] = s;
    }
  }
  f.heights_m_.assign(static_cast<std::size_t>(f.columns_) * static_cast<std::size_t>(f.rows_),
                      0.0);
  double peak = 0.0;
  for (int r = 0; r < f.rows_; ++r) {
    for (int c = 0; c < f.columns_; ++c) {
      double s = 0.0;
      for (int k = 0; k <= 2 * radius; ++k)
        s += kernel[static_cast<std::size_t>(k)] * along_x[idx(c, r + k, f.columns_)];
      f.heights_m_[idx(c, r, f.columns_)] = s;
      peak = std::max(peak, std::abs(s));
    }
  }
  const double gain = peak > 0 ? amplitude_m / peak : 0.0;
  for (double& h : f.heights_m_) h *= gain;
  const auto [lo, hi] = std::minmax_element(f.heights_m_.begin(), f.heights_m_.end());
  f.min_m_ = *lo;
  f.max_m_ = *hi;
  return f;
}

double HeightField::at(int column, int row) const {
  return heights_m_[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
                    static_cast<std::size_t>(column)];
}

double HeightField::height_m(double x_m, double y_m) const {
  const double u = (x_m - x0_m_) / spacing_m_;
  const double v = (y_m - y0_m_) / spacing_m_;
  if (!(u >= 0 && v >= 0 && u <= columns_ - 1 && v <= rows_ - 1)) return 0.0;
  const int c = std::min(static_cast<int>(u), columns_ - 2);
  const int r = std::min(static_cast<int>(v), rows_ - 2);
  const double fu = u - c;
  const double fv = v - r;
  return (1 - fu) * (1 - fv) * at(c, r) + fu * (1 - fv) * at(c + 1, r) +
         (1 - fu) * fv * at(c, r + 1) + fu * fv * at(c + 1, r + 1);
}

double HeightField::highest_m(double x_lo_m, double x_hi_m, double y_lo_m, double y_hi_m) const {
  const int c0 = std::max(0, static_cast<int>(std::floor((x_lo_m - x0_m_) / spacing_m_)));
  const int c1 = std::min(columns_ - 1, static_cast<int>(std::ceil((x_hi_m - x0_m_) / spacing_m_)));
  const int r0 = std::max(0, static_cast<int>(std::floor((y_lo_m - y0_m_) / spacing_m_)));
  const int r1 = std::min(rows_ - 1, static_cast<int>(std::ceil((y_hi_m - y0_m_) / spacing_m_)));
  double best = 0.0;
  bool any = false;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      best = any ? std::max(best, at(c, r)) : at(c, r);
      any = true;
    }
  }
  return best;
}

}  // namespace gaitcoach::sim
