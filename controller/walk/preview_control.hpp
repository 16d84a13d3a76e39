#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "controller/uses.hpp"

namespace gaitcoach::controller {

// One horizontal axis of the cart-table (linear inverted pendulum) model: the centre of mass at
// constant height, driven by its jerk.
struct CartState {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

// What Kajita et al. 2003 preview control computes once for a period, a CoM height and weights.
// Control law, with e(i) = p(i) - p_ref(i) and p = c - (z_c / g) c'':
//   u(k) = -Gi sum_{i<=k} e(i) - Gx x(k) - sum_{j=1..N} Gd(j) p_ref(k + j)
struct PreviewGains {
  double dt_s = 0.0;
  double com_height_m = 0.0;
  double gravity_mps2 = 0.0;
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();  // x(k+1) = a x(k) + b u(k)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();           // p(k) = c x(k)
  double integral_gain = 0.0;                                  // Gi
  Eigen::RowVector3d state_gain = Eigen::RowVector3d::Zero();  // Gx
  std::vector<double> preview_gain;                            // Gd(1..N), stored at [0..N-1]
  int riccati_iterations = 0;  // how many the discrete Riccati equation took to converge
};

// Throws InputError naming the parameter when dt_s, com_height_m, preview_horizon_s,
// zmp_error_weight, jerk_weight or gravity_mps2 is not positive and finite, the horizon is
// shorter than one period or longer than 100000, or the Riccati iteration does not converge.
PreviewGains compute_preview_gains(double dt_s, double com_height_m, double preview_horizon_s,
                                   double zmp_error_weight = 1.0, double jerk_weight = 1e-6,
                                   double gravity_mps2 = 9.81);

// Preview control of one axis. The gains are shared between copies (a controller for x and a
// copy of it for y share one PreviewGains); each copy keeps its own integrated ZMP error.
// Deterministic: the same states and windows give bit-identical results.
class PreviewController {
 public:
  // Q weighs the ZMP error, R the jerk (Kajita et al. use Q = 1, R = 1e-6).
  PreviewController(double dt_s, double com_height_m, double preview_horizon_s, double q = 1.0,
                    double r = 1e-6);
  explicit PreviewController(std::shared_ptr<const PreviewGains> gains);

  // One period. zmp_reference_window[j] is p_ref(k + j) for the current step k, j = 0..N
  // (window_size() values). A shorter window, as at the end of a plan, is continued with its
  // last value; an empty one, or a non-finite value in state or window, is an InputError.
  CartState step(const CartState& state, std::span<const double> zmp_reference_window);

  double zmp_m(const CartState& state) const;
  // The jerk applied by the last step, and the sum of ZMP errors so far (m, one per step).
  double last_jerk_mps3() const { return last_jerk_mps3_; }
  double integrated_error_m() const { return integrated_error_m_; }
  void reset();

  int preview_steps() const { return static_cast<int>(gains_->preview_gain.size()); }
  std::size_t window_size() const { return gains_->preview_gain.size() + 1; }
  double dt_s() const { return gains_->dt_s; }
  const PreviewGains& gains() const { return *gains_; }

 private:
  std::shared_ptr<const PreviewGains> gains_;
  double integrated_error_m_ = 0.0;
  double last_jerk_mps3_ = 0.0;
};

}  // namespace gaitcoach::controller
