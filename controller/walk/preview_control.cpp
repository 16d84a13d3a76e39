#include "controller/walk/preview_control.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

namespace {

constexpr int kMaxPreviewSteps = 100000;
constexpr int kMaxRiccatiIterations = 200000;
constexpr double kRiccatiRelativeTolerance = 1e-12;

void require_positive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream msg;
    msg << "preview control: " << name << " must be positive and finite (got " << value << ")";
    throw InputError(msg.str());
  }
}

}  // namespace

PreviewGains compute_preview_gains(double dt_s, double com_height_m, double preview_horizon_s,
                                   double zmp_error_weight, double jerk_weight,
                                   double gravity_mps2) {
  require_positive(dt_s, "dt_s");
  require_positive(com_height_m, "com_height_m");
  require_positive(preview_horizon_s, "preview_horizon_s");
  require_positive(zmp_error_weight, "the ZMP error weight Q");
  require_positive(jerk_weight, "the jerk weight R");
  require_positive(gravity_mps2, "gravity_mps2");
  const double steps = std::round(preview_horizon_s / dt_s);
  if (steps < 1.0 || steps > kMaxPreviewSteps) {
    std::ostringstream msg;
    msg << "preview control: preview_horizon_s " << preview_horizon_s << " at dt_s " << dt_s
        << " gives " << steps << " preview steps, expected 1.." << kMaxPreviewSteps;
    throw InputError(msg.str());
  }
  const int n = static_cast<int>(steps);

  PreviewGains g;
  g.dt_s = dt_s;
  g.com_height_m = com_height_m;
  g.gravity_mps2 = gravity_mps2;
  g.a << 1.0, dt_s, dt_s * dt_s / 2.0, 0.0, 1.0, dt_s, 0.0, 0.0, 1.0;
  g.b << dt_s * dt_s * dt_s / 6.0, dt_s * dt_s / 2.0, dt_s;
  g.c << 1.0, 0.0, -com_height_m / gravity_mps2;

  // Katayama's augmented system: the ZMP error and the state's increment, driven by the
  // jerk's increment. Its optimal feedback, summed over time, is the integral-plus-state law.
  Eigen::Matrix4d at = Eigen::Matrix4d::Zero();
  at(0, 0) = 1.0;
  at.block<1, 3>(0, 1) = g.c * g.a;
  at.block<3, 3>(1, 1) = g.a;
  Eigen::Vector4d bt;
  bt(0) = g.c * g.b;
  bt.tail<3>() = g.b;
  Eigen::Matrix4d qt = Eigen::Matrix4d::Zero();
  qt(0, 0) = zmp_error_weight;
  const double r = jerk_weight;

  Eigen::Matrix4d p = qt;
  bool converged = false;
  for (int it = 1; it <= kMaxRiccatiIterations; ++it) {
    const Eigen::RowVector4d btp_at = bt.transpose() * p * at;
    const double s = r + bt.dot(p * bt);
    Eigen::Matrix4d next = at.transpose() * p * at - btp_at.transpose() * btp_at / s + qt;
    next = (next + next.transpose()) / 2.0;  // keep rounding from breaking the symmetry
    const double change = (next - p).cwiseAbs().maxCoeff();
    p = next;
    if (change <= kRiccatiRelativeTolerance * p.cwiseAbs().maxCoeff()) {
      g.riccati_iterations = it;
      converged = true;
      break;
    }
  }
  if (!converged) {
    std::ostringstream msg;
    msg << "preview control: the Riccati equation did not converge in " << kMaxRiccatiIterations
        << " iterations for dt_s " << dt_s << ", com_height_m " << com_height_m << ", Q "
        << zmp_error_weight << ", R " << jerk_weight;
    throw InputError(msg.str());
  }

  const double s = r + bt.dot(p * bt);
  const Eigen::RowVector4d k = bt.transpose() * p * at / s;
  g.integral_gain = k(0);
  g.state_gain = k.tail<3>();

  const Eigen::Matrix4d closed = at - bt * k;
  Eigen::Vector4d x = -closed.transpose() * p * Eigen::Vector4d::UnitX();
  g.preview_gain.resize(static_cast<std::size_t>(n));
  g.preview_gain[0] = -g.integral_gain;
  for (int j = 1; j < n; ++j) {
    g.preview_gain[static_cast<std::size_t>(j)] = bt.dot(x) / s;
    x = closed.transpose() * x;
  }
  return g;
}

PreviewController::PreviewController(double dt_s, double com_height_m, double preview_horizon_s,
                                     double q, double r)
    : gains_(std::make_shared<const PreviewGains>(
          compute_preview_gains(dt_s, com_height_m, preview_horizon_s, q, r))) {}

PreviewController::PreviewController(std::shared_ptr<const PreviewGains> gains)
    : gains_(std::move(gains)) {
  if (!gains_ || gains_->preview_gain.empty()) {
    throw InputError("preview control: a controller needs computed gains");
  }
}

double PreviewController::zmp_m(const CartState& state) const {
  return state.position_m + gains_->c(2) * state.acceleration_mps2;
}

CartState PreviewController::step(const CartState& state,
                                  std::span<const double> zmp_reference_window) {
  if (zmp_reference_window.empty()) {
    throw InputError("preview control: the ZMP reference window is empty");
  }
  if (!std::isfinite(state.position_m) || !std::isfinite(state.velocity_mps) ||
      !std::isfinite(state.acceleration_mps2)) {
    throw InputError("preview control: the cart state is not finite");
  }
  const PreviewGains& g = *gains_;
  const std::size_t n = g.preview_gain.size();
  const std::size_t last = zmp_reference_window.size() - 1;
  double preview_term = 0.0;
  for (std::size_t j = 1; j <= n; ++j) {
    const double ref = zmp_reference_window[std::min(j, last)];
    if (!std::isfinite(ref)) {
      throw InputError("preview control: ZMP reference window value " + std::to_string(j) +
                       " is not finite");
    }
    preview_term += g.preview_gain[j - 1] * ref;
  }
  if (!std::isfinite(zmp_reference_window[0])) {
    throw InputError("preview control: ZMP reference window value 0 is not finite");
  }
  const Eigen::Vector3d x(state.position_m, state.velocity_mps, state.acceleration_mps2);
  integrated_error_m_ += g.c.dot(x) - zmp_reference_window[0];
  last_jerk_mps3_ = -g.integral_gain * integrated_error_m_ - g.state_gain.dot(x) - preview_term;
  const Eigen::Vector3d next = g.a * x + g.b * last_jerk_mps3_;
  return {next(0), next(1), next(2)};
}

void PreviewController::reset() {
  integrated_error_m_ = 0.0;
  last_jerk_mps3_ = 0.0;
}

}  // namespace gaitcoach::controller
