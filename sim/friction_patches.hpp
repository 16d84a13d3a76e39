#pragma once

#include <random>
#include <vector>

#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// Source 3 of the uncertainty model as data: a friction factor per square carpet patch over
// the floor area; 1 outside it.
class FrictionPatches {
 public:
  // Each patch's factor is 1 + U(−variation, variation), drawn row by row (x fastest).
  static FrictionPatches generate(const PatchFrictionConfig& config, const FloorAreaConfig& area,
                                  double variation, std::mt19937_64& rng);

  double factor_at(double x_m, double y_m) const;
  const std::vector<double>& factors() const { return factors_; }
  int columns() const { return columns_; }
  int rows() const { return rows_; }

 private:
  double x0_m_ = 0.0;
  double y0_m_ = 0.0;
  double patch_m_ = 1.0;
  int columns_ = 0;
  int rows_ = 0;
  std::vector<double> factors_;
};

}  // namespace gaitcoach::sim
