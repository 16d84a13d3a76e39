#include "sim/friction_patches.hpp"
#include "sim/uses.hpp"

#include <algorithm>
#include <cmath>

namespace gaitcoach::sim {

FrictionPatches FrictionPatches::generate(const PatchFrictionConfig& config,
                                          const FloorAreaConfig& area, double variation,
                                          std::mt19937_64& rng) {
  FrictionPatches p;
  p.x0_m_ = area.x_min_m;
  p.y0_m_ = -area.half_width_m;
  p.patch_m_ = config.patch_m;
  p.columns_ =
      std::max(1, static_cast<int>(std::ceil((area.x_max_m - area.x_min_m) / config.patch_m)));
  p.rows_ = std::max(1, static_cast<int>(std::ceil(2.0 * area.half_width_m / config.patch_m)));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  p.factors_.resize(static_cast<std::size_t>(p.columns_) * static_cast<std::size_t>(p.rows_));
  for (double& f : p.factors_) f = 1.0 + variation * unit(rng);
  return p;
}

double FrictionPatches::factor_at(double x_m, double y_m) const {
  const double u = std::floor((x_m - x0_m_) / patch_m_);
  const double v = std::floor((y_m - y0_m_) / patch_m_);
  if (!(u >= 0 && v >= 0 && u < columns_ && v < rows_)) return 1.0;
  return factors_[static_cast<std::size_t>(v) * static_cast<std::size_t>(columns_) +
                  static_cast<std::size_t>(u)];
}

}  // namespace gaitcoach::sim
