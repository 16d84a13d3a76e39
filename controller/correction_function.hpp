#pragma once

#include <array>

#include "controller/foot_correction.hpp"

namespace gaitcoach {

// Algorithm 1's correction(S(t)): feet displacements from the smoothed accelerometer at walk
// cycle position t. The learned LwrPolicy is one; a test or a new learner is another.
class CorrectionFunction {
 public:
  virtual ~CorrectionFunction() = default;
  // smoothed = {AccX, AccY} in m/s^2, running means as the demonstrations recorded them.
  virtual FootCorrection correction(int t, const std::array<double, 2>& smoothed) const = 0;
};

}  // namespace gaitcoach
