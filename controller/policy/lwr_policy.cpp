#include "controller/policy/lwr_policy.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

nlohmann::json matrix_json(const Eigen::Matrix2d& m) {
  return nlohmann::json::array(
      {nlohmann::json::array({m(0, 0), m(0, 1)}), nlohmann::json::array({m(1, 0), m(1, 1)})});
}

}  // namespace

Eigen::Matrix2d demonstration_covariance(const std::vector<Demonstration>& demonstrations) {
  const std::size_t n = demonstrations.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  if (n < 2) return cov;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& d : demonstrations) mean += Eigen::Vector2d(d.sensors[0], d.sensors[1]);
  mean /= static_cast<double>(n);
  for (const auto& d : demonstrations) {
    const Eigen::Vector2d e = Eigen::Vector2d(d.sensors[0], d.sensors[1]) - mean;
    cov += e * e.transpose();
  }
  return cov / static_cast<double>(n - 1);
}

LwrPolicy::LwrPolicy(int T, std::vector<Demonstration> demonstrations, LwrKernel kernel)
    : T_(T), demonstrations_(std::move(demonstrations)), kernel_(kernel) {
  if (T_ <= 0) throw InputError("LWR policy: the walk cycle length T must be positive");
  if (!(kernel_.gaussian_bandwidth >= 0) || !std::isfinite(kernel_.gaussian_bandwidth)) {
    throw InputError("LWR policy: the Gaussian kernel's bandwidth must be a positive number");
  }
  for (std::size_t i = 0; i < demonstrations_.size(); ++i) {
    const auto& d = demonstrations_[i];
    if (d.t < 0 || d.t >= T_) {
      throw InputError("LWR policy: demonstration " + std::to_string(i) +
                       " has t = " + std::to_string(d.t) + ", outside the walk cycle [0, " +
                       std::to_string(T_) + ")");
    }
    const auto c = d.correction.as_array();
    if (!std::isfinite(d.sensors[0]) || !std::isfinite(d.sensors[1]) ||
        !std::all_of(c.begin(), c.end(), [](double v) { return std::isfinite(v); })) {
      throw InputError("LWR policy: demonstration " + std::to_string(i) +
                       " has a non-finite reading or correction");
    }
  }
  covariance_ = demonstration_covariance(demonstrations_);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance_);
  Eigen::Vector2d lambda = eig.eigenvalues();
  const double floor =
      std::max(kRelativeEigenFloor * std::max(lambda.maxCoeff(), 0.0), kAbsoluteEigenFloor);
  for (int k = 0; k < 2; ++k) {
    if (!(lambda(k) >= floor)) {
      lambda(k) = floor;
      regularised_ = true;
    }
  }
  const Eigen::Matrix2d V = eig.eigenvectors();
  metric_ = V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  whiten_ = lambda.cwiseInverse().cwiseSqrt().asDiagonal() * V.transpose();

  buckets_.resize(static_cast<std::size_t>(T_));
  for (const auto& d : demonstrations_) {
    Bucket& b = buckets_[static_cast<std::size_t>(d.t)];
    const Eigen::Vector2d z = whiten_ * Eigen::Vector2d(d.sensors[0], d.sensors[1]);
    b.zx.push_back(z(0));
    b.zy.push_back(z(1));
    const auto c = d.correction.as_array();
    for (std::size_t k = 0; k < 4; ++k) {
      b.c_min[k] = b.c.empty() ? c[k] : std::min(b.c_min[k], c[k]);
      b.c_max[k] = b.c.empty() ? c[k] : std::max(b.c_max[k], c[k]);
    }
    b.c.push_back(c);
  }
}

std::size_t LwrPolicy::count_at(int t) const {
  return buckets_[static_cast<std::size_t>(((t % T_) + T_) % T_)].c.size();
}

const LwrPolicy::Bucket* LwrPolicy::weigh(int t, const std::array<double, 2>& s,
                                          std::vector<double>& d, double& zx, double& zy) const {
  const Bucket& b = buckets_[static_cast<std::size_t>(((t % T_) + T_) % T_)];
  const std::size_t n = b.c.size();
  if (n == 0 || !std::isfinite(s[0]) || !std::isfinite(s[1])) return nullptr;
  zx = whiten_(0, 0) * s[0] + whiten_(0, 1) * s[1];
  zy = whiten_(1, 0) * s[0] + whiten_(1, 1) * s[1];
  d.resize(n);
  double m_min = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = zx - b.zx[i];
    const double dy = zy - b.zy[i];
    d[i] = std::sqrt(dx * dx + dy * dy);
    m_min = std::min(m_min, d[i]);
  }
  for (std::size_t i = 0; i < n; ++i) d[i] = weight(d[i], m_min);
  return &b;
}

// The weights are computed here rather than through weigh(): keeping them in this one pass pair
// makes the query, asked every gated control cycle, faster (bench_lwr at 20 000 points:
// about 2.8 us against 2.9-4.2 us through weigh()).
FootCorrection LwrPolicy::correction(int t, const std::array<double, 2>& s) const {
  const Bucket& b = buckets_[static_cast<std::size_t>(((t % T_) + T_) % T_)];
  const std::size_t n = b.c.size();
  if (n == 0 || !std::isfinite(s[0]) || !std::isfinite(s[1])) return {};
  const double zx = whiten_(0, 0) * s[0] + whiten_(0, 1) * s[1];
  const double zy = whiten_(1, 0) * s[0] + whiten_(1, 1) * s[1];
  thread_local std::vector<double> m;
  m.resize(n);
  double m_min = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = zx - b.zx[i];
    const double dy = zy - b.zy[i];
    m[i] = std::sqrt(dx * dx + dy * dy);
    m_min = std::min(m_min, m[i]);
  }
  double sum_d = 0.0;
  std::array<double, 4> sum_c{};
  for (std::size_t i = 0; i < n; ++i) {
    const double d = weight(m[i], m_min);
    sum_d += d;
    for (std::size_t k = 0; k < 4; ++k) sum_c[k] += d * b.c[i][k];
  }
  for (double& v : sum_c) v /= sum_d;
  return FootCorrection::from_array(sum_c);
}

FootCorrection LwrPolicy::linear_correction(int t, const std::array<double, 2>& s) const {
  thread_local std::vector<double> d;
  double zx = 0.0, zy = 0.0;
  const Bucket* b = weigh(t, s, d, zx, zy);
  if (!b) return {};
  // Normal equations of the weighted fit in whitened readings relative to the query, u_i =
  // (1, z_i - z): A = sum d_i u_i u_i^T, r_k = sum d_i u_i c_ik; the intercept is the estimate.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 4> r = Eigen::Matrix<double, 3, 4>::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Eigen::Vector3d u(1.0, b->zx[i] - zx, b->zy[i] - zy);
    A.noalias() += d[i] * u * u.transpose();
    for (int k = 0; k < 4; ++k) r.col(k) += d[i] * b->c[i][static_cast<std::size_t>(k)] * u;
  }
  const double ridge = kLinearRidge * A(0, 0);
  A(1, 1) += ridge;
  A(2, 2) += ridge;
  const Eigen::Matrix<double, 3, 4> coef = A.ldlt().solve(r);
  std::array<double, 4> c{};
  for (std::size_t k = 0; k < 4; ++k) {
    const double v = coef(0, static_cast<int>(k));
    c[k] = std::isfinite(v) ? std::clamp(v, b->c_min[k], b->c_max[k]) : 0.0;
  }
  return FootCorrection::from_array(c);
}

nlohmann::json LwrPolicy::describe() const {
  nlohmann::ordered_json j;
  j["policy"] = "lwr";
  j["T"] = T_;
  j["kernel"] = kernel_.name();
  if (kernel_.gaussian()) j["bandwidth"] = kernel_.gaussian_bandwidth;
  j["points"] = demonstrations_.size();
  j["covariance"] = matrix_json(covariance_);
  j["metric"] = matrix_json(metric_);
  j["regularised"] = regularised_;
  nlohmann::json per_t = nlohmann::json::array();
  for (const auto& b : buckets_) per_t.push_back(b.c.size());
  j["points_per_t"] = per_t;
  return j;
}

void save_policy_directory(const std::filesystem::path& dir, const LwrPolicy& policy,
                           const nlohmann::json& extra,
                           const std::map<std::string, std::string>& extra_files) {
  const std::filesystem::path tmp = dir.string() + ".tmp";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  DemonstrationSet set;
  set.points = policy.demonstrations();
  write_demonstrations_csv(tmp / "demonstrations.csv", set);
  nlohmann::ordered_json info = policy.describe();
  info["demonstrations"] = "demonstrations.csv";
  for (const auto& [key, value] : extra.items()) {
    if (!info.contains(key)) info[key] = value;
  }
  write_file_atomic(tmp / "policy.json", info.dump(2) + "\n");
  for (const auto& [name, contents] : extra_files) {
    if (name.empty() || name.find('/') != std::string::npos || name == "policy.json" ||
        name == "demonstrations.csv") {
      throw std::logic_error("save_policy_directory: bad extra file name '" + name + "'");
    }
    write_file_atomic(tmp / name, contents);
  }

  const std::filesystem::path old = dir.string() + ".old";
  std::filesystem::remove_all(old);
  if (std::filesystem::exists(dir)) std::filesystem::rename(dir, old);
  std::filesystem::rename(tmp, dir);
  std::filesystem::remove_all(old);
}

nlohmann::json load_policy_info(const std::filesystem::path& dir) {
  if (std::error_code ignored; !std::filesystem::is_directory(dir, ignored)) {
    throw InputError(dir.string() + ": not a policy directory (missing folder)");
  }
  const auto path = dir / "policy.json";
  nlohmann::json info = read_json_file(path);
  if (!info.is_object() || info.value("policy", std::string()) != "lwr" || !info.contains("T") ||
      !info["T"].is_number_integer()) {
    throw InputError(path.string() + ": expected {\"policy\": \"lwr\", \"T\": integer, ...}");
  }
  return info;
}

LwrPolicy load_policy_directory(const std::filesystem::path& dir, LwrKernel kernel) {
  const nlohmann::json info = load_policy_info(dir);
  const int T = json_whole_number<int>(info["T"], "T", (dir / "policy.json").string());
  if (T <= 0) throw InputError((dir / "policy.json").string() + ": T must be positive");
  const auto csv = dir / "demonstrations.csv";
  DemonstrationSet set = read_demonstrations_csv(csv, T);
  if (info.contains("points") &&
      (!info["points"].is_number_unsigned() || info["points"].get<std::size_t>() != set.size())) {
    throw InputError((dir / "policy.json").string() + ": \"points\" is " + info["points"].dump() +
                     " but " + csv.string() + " has " + std::to_string(set.size()) +
                     " rows (truncated file?)");
  }
  return LwrPolicy(T, std::move(set.points), kernel);
}

int policy_smoothing_window(const std::filesystem::path& dir) {
  return smoothing_window_field(load_policy_info(dir), (dir / "policy.json").string());
}

double policy_correction_speed_mm_per_s(const std::filesystem::path& dir) {
  const nlohmann::json info = load_policy_info(dir);
  const auto speed = info.find("median_correction_speed_mm_per_s");
  if (speed == info.end() || !speed->is_number() || !(speed->get<double>() > 0)) {
    throw InputError((dir / "policy.json").string() +
                     ": no positive median_correction_speed_mm_per_s, which "
                     "closed-loop-limited follows (train the policy again with gaitcoach "
                     "train; the teacher's corrections must have moved)");
  }
  return speed->get<double>();
}

}  // namespace gaitcoach::controller
