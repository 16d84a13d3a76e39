#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <utility>

#include "controller/uses.hpp"
#include "robot/foot_correction.hpp"

namespace gaitcoach::controller {

// Algorithm 1's correction(S(t)): feet displacements from the smoothed accelerometer at walk
// cycle position t. The learned LwrPolicy is one; a test or a new learner is another.
class CorrectionFunction {
 public:
  virtual ~CorrectionFunction() = default;
  // smoothed = {AccX, AccY} in m/s^2, running means as the demonstrations recorded them.
  virtual FootCorrection correction(int t, const std::array<double, 2>& smoothed) const = 0;
};

// A correction function learned on a cycle of T_from positions, used on a cycle of T_to
// positions (the transfer experiment: the policy learned on one engine's cycle corrects another
// engine's): position t of the new cycle asks for the same fraction of the old cycle's period,
// round(t * T_from / T_to) mod T_from.
class RescaledCorrection : public CorrectionFunction {
 public:
  RescaledCorrection(std::shared_ptr<const CorrectionFunction> inner, int T_from, int T_to)
      : inner_(std::move(inner)), T_from_(T_from), T_to_(T_to) {}
  FootCorrection correction(int t, const std::array<double, 2>& smoothed) const override {
    const long mapped = std::lround(static_cast<double>(t) * T_from_ / T_to_) % T_from_;
    return inner_->correction(static_cast<int>(mapped), smoothed);
  }

 private:
  std::shared_ptr<const CorrectionFunction> inner_;
  int T_from_;
  int T_to_;
};

}  // namespace gaitcoach::controller
