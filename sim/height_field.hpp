#pragma once

#include <random>
#include <vector>

#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// Source 4 of the uncertainty model as data: floor heights on a regular grid over the floor
// area, row-major with x fastest (Bullet's heightfield layout).
class HeightField {
 public:
  // A smooth random field: white noise blurred by a Gaussian of standard deviation
  // correlation_length / 2 (the field's correlation then falls to 1/e at correlation_length),
  // normalised so that its largest |height| is `amplitude_m`.
  static HeightField generate(const UnevenFloorConfig& config, const FloorAreaConfig& area,
                              double amplitude_m, std::mt19937_64& rng);

  int columns() const { return columns_; }  // along x
  int rows() const { return rows_; }        // along y
  double spacing_m() const { return spacing_m_; }
  double x0_m() const { return x0_m_; }
  double y0_m() const { return y0_m_; }
  double x_max_m() const { return x0_m_ + (columns_ - 1) * spacing_m_; }
  double y_max_m() const { return y0_m_ + (rows_ - 1) * spacing_m_; }
  double at(int column, int row) const;
  const std::vector<double>& heights_m() const { return heights_m_; }
  double min_m() const { return min_m_; }
  double max_m() const { return max_m_; }

  // Bilinear between grid points; 0 outside the grid. (Bullet splits each cell into two
  // triangles; at these wavelengths the two differ by far less than a micrometre.)
  double height_m(double x_m, double y_m) const;
  // The highest grid height within the rectangle (0 if none of it lies on the grid).
  double highest_m(double x_lo_m, double x_hi_m, double y_lo_m, double y_hi_m) const;

 private:
  int columns_ = 0;
  int rows_ = 0;
  double spacing_m_ = 0.0;
  double x0_m_ = 0.0;
  double y0_m_ = 0.0;
  double min_m_ = 0.0;
  double max_m_ = 0.0;
  std::vector<double> heights_m_;
};

}  // namespace gaitcoach::sim
