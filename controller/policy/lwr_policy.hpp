#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/correction_function.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Σ, the covariance of the demonstrations' sensor readings S = {AccX, AccY} over the whole set
// (all cycle positions), with n - 1 in the denominator.
Eigen::Matrix2d demonstration_covariance(const std::vector<Demonstration>& demonstrations);

// The kernel of the weights d_i over the Mahalanobis distance m_i = sqrt((S - S_i)^T Σ^-1 (S -
// S_i)). The paper calls its kernel Gaussian; its formula, the default here, is exp(-m_i), a
// Laplacian kernel, and is named for what it is. gaussian_bandwidth > 0, an addition
// (docs/deviations.md, "The kernel"): d_i = exp(-m_i^2 / (2 h^2)), h in the same whitened units.
struct LwrKernel {
  double gaussian_bandwidth = 0.0;  // 0: exp(-m)
  bool gaussian() const { return gaussian_bandwidth > 0; }
  std::string name() const { return gaussian() ? "gaussian" : "exp(-mahalanobis distance)"; }
};

// The learned correction policy of the RoboCup paper (Section 2.5): locally weighted regression
// over the demonstrations at the same cycle position t,
//   d_i = exp(-sqrt((S - S_i(t))^T Σ^-1 (S - S_i(t)))),   C = Σ_i d_i C_i(t) / Σ_i d_i,
// or with the Gaussian kernel of LwrKernel.
//
// Regularisation: Σ's eigenvalues are raised to at least max(kRelativeEigenFloor · largest,
// kAbsoluteEigenFloor) before inverting, so that a set whose readings lie on a line (or a single
// point, or none) still gives a finite metric; a well-spread set is left as it is.
// Numerics: the weights are computed as exp(-(m_i - min_j m_j)) (the Gaussian's as
// exp(-(m_i^2 - min_j m_j^2) / 2h^2)), the common factor cancelling in the ratio, so a query far
// from every demonstration still gets the nearest ones' corrections instead of 0/0.
// A position with no demonstrations gives zero correction.
//
// The demonstrations are indexed by t, their readings stored whitened (W S_i with Σ^-1 = WᵀW),
// so a query costs one subtraction, norm and exp per demonstration at that t.
class LwrPolicy : public CorrectionFunction {
 public:
  static constexpr double kRelativeEigenFloor = 1e-6;
  static constexpr double kAbsoluteEigenFloor = 1e-6;  // (m/s^2)^2

  // Throws InputError for T <= 0, a demonstration with t outside [0, T), a non-finite value or
  // a negative or non-finite bandwidth.
  LwrPolicy(int T, std::vector<Demonstration> demonstrations, LwrKernel kernel = {});

  FootCorrection correction(int t, const std::array<double, 2>& smoothed) const override;
  // Locally weighted linear regression with the same weights d_i: the correction at S of the
  // line C ~ a + B (S_i - S) fitted to the demonstrations at t by weighted least squares
  // (a slope penalty of kLinearRidge times the weights' sum keeps it defined when the readings
  // do not spread), each axis held within the corrections demonstrated at t. The kernel average
  // of correction() is pulled toward the corrections most often given at t, and more so the
  // further S lies from most demonstrations; a local line is not, up to the largest correction
  // the teacher gave there.
  FootCorrection linear_correction(int t, const std::array<double, 2>& smoothed) const;
  static constexpr double kLinearRidge = 1e-3;

  int T() const { return T_; }
  const std::vector<Demonstration>& demonstrations() const { return demonstrations_; }
  std::size_t count_at(int t) const;
  const Eigen::Matrix2d& covariance() const { return covariance_; }  // Σ as fitted
  const Eigen::Matrix2d& metric() const { return metric_; }          // the Σ^-1 used (regularised)
  bool regularised() const { return regularised_; }
  const LwrKernel& kernel() const { return kernel_; }
  nlohmann::json describe() const;

 private:
  struct Bucket {
    std::vector<double> zx, zy;  // whitened readings
    std::vector<std::array<double, 4>> c;
    std::array<double, 4> c_min{}, c_max{};  // each axis' range of corrections
  };
  // The weights d_i of the demonstrations at t for the reading s (scaled by exp(min_j m_j)),
  // and s whitened; nullptr for a position without demonstrations or a non-finite reading.
  const Bucket* weigh(int t, const std::array<double, 2>& s, std::vector<double>& d, double& zx,
                      double& zy) const;
  // The weight of a demonstration at distance m, relative to the nearest one's at m_min.
  double weight(double m, double m_min) const {
    if (!kernel_.gaussian()) return std::exp(m_min - m);
    const double h2 = 2.0 * kernel_.gaussian_bandwidth * kernel_.gaussian_bandwidth;
    return std::exp((m_min * m_min - m * m) / h2);
  }
  int T_;
  std::vector<Demonstration> demonstrations_;
  LwrKernel kernel_;
  Eigen::Matrix2d covariance_;
  Eigen::Matrix2d metric_;
  Eigen::Matrix2d whiten_;
  bool regularised_ = false;
  std::vector<Bucket> buckets_;
};

// LwrPolicy::linear_correction as a correction function, for Algorithm 1.
class LinearLwrCorrection : public CorrectionFunction {
 public:
  explicit LinearLwrCorrection(std::shared_ptr<const LwrPolicy> lwr) : lwr_(std::move(lwr)) {}
  FootCorrection correction(int t, const std::array<double, 2>& smoothed) const override {
    return lwr_->linear_correction(t, smoothed);
  }
  int T() const { return lwr_->T(); }

 private:
  std::shared_ptr<const LwrPolicy> lwr_;
};

// A POLICY_DIR:
//   policy.json         {"policy": "lwr", "T", "points", "covariance", "metric", "regularised",
//                        "points_per_t", plus `extra` (the selection report, the sources)}
//   demonstrations.csv  the demonstrations the policy was fitted on
//   any `extra_files` (name -> contents), e.g. the sensor-joint model beside it
// Written into a temporary directory beside `dir` and renamed into place.
void save_policy_directory(const std::filesystem::path& dir, const LwrPolicy& policy,
                           const nlohmann::json& extra = nlohmann::json::object(),
                           const std::map<std::string, std::string>& extra_files = {});
// Throws InputError for a missing folder or file, a policy.json that is not an "lwr" policy with
// an integer T, or whose "points" disagrees with the CSV, and every error of the CSV reader.
LwrPolicy load_policy_directory(const std::filesystem::path& dir, LwrKernel kernel = {});
// The running mean's window (control cycles) the policy's demonstrations were smoothed with:
// policy.json's smoothing_window, SensorSmoother::kDefaultWindow when an older one has none.
// Throws InputError naming the file for one that is not a positive integer.
int policy_smoothing_window(const std::filesystem::path& dir);
// How fast the teacher's corrections typically moved (policy.json's
// median_correction_speed_mm_per_s, median_correction_speed_mm_per_s of the demonstrations), the
// rate closed-loop-limited follows. Throws InputError naming the file when it is missing or not
// positive.
double policy_correction_speed_mm_per_s(const std::filesystem::path& dir);
// policy.json as written, for callers that want the extra fields.
nlohmann::json load_policy_info(const std::filesystem::path& dir);

}  // namespace gaitcoach::controller
