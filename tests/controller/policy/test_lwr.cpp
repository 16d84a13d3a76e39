#include "controller/policy/lwr_policy.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <random>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

std::vector<Demonstration> random_demonstrations(std::mt19937_64& rng, int T, int n) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> position(0, T - 1);
  std::vector<Demonstration> out;
  for (int i = 0; i < n; ++i) {
    Demonstration d;
    d.t = position(rng);
    const double a = normal(rng), b = normal(rng);
    d.sensors = {0.3 + 1.5 * a, -0.2 + 0.6 * a + 0.8 * b};  // correlated, as AccX and AccY are
    d.correction = {10 * normal(rng), 10 * normal(rng), 10 * normal(rng), 10 * normal(rng)};
    d.time_s = 0.02 * i;
    out.push_back(d);
  }
  return out;
}

// The paper's formula, written out: d_i = exp(-sqrt((S - S_i)^T Sigma^-1 (S - S_i))),
// C = sum d_i C_i / sum d_i over the demonstrations at t, Sigma the sample covariance of all.
template <typename Real = double>
FootCorrection brute_force(const std::vector<Demonstration>& demos, int t,
                           const std::array<double, 2>& s) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& d : demos) mean += Eigen::Vector2d(d.sensors[0], d.sensors[1]);
  mean /= demos.size();
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();
  for (const auto& d : demos) {
    const Eigen::Vector2d e = Eigen::Vector2d(d.sensors[0], d.sensors[1]) - mean;
    sigma += e * e.transpose();
  }
  sigma /= demos.size() - 1;
  const Eigen::Matrix2d inv = sigma.inverse();
  Real sum_d = 0;
  std::array<Real, 4> sum_c{};
  for (const auto& d : demos) {
    if (d.t != t) continue;
    const Eigen::Vector2d q(s[0] - d.sensors[0], s[1] - d.sensors[1]);
    const Real w = std::exp(-std::sqrt(static_cast<Real>(q.dot(inv * q))));
    sum_d += w;
    const auto c = d.correction.as_array();
    for (int k = 0; k < 4; ++k) sum_c[k] += w * c[k];
  }
  if (sum_d == 0) return {};
  std::array<double, 4> out{};
  for (int k = 0; k < 4; ++k) out[k] = static_cast<double>(sum_c[k] / sum_d);
  return FootCorrection::from_array(out);
}

TEST(LwrPolicy, MatchesTheFormulaOnRandomData) {
  std::mt19937_64 rng(7);
  const int T = 6;
  const auto demos = random_demonstrations(rng, T, 400);
  const LwrPolicy policy(T, demos);
  EXPECT_FALSE(policy.regularised());
  std::normal_distribution<double> normal(0.0, 2.0);
  for (int q = 0; q < 200; ++q) {
    const int t = q % T;
    const std::array<double, 2> s{normal(rng), normal(rng)};
    const auto got = policy.correction(t, s).as_array();
    const auto want = brute_force(demos, t, s).as_array();
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 1e-9 * (1 + std::abs(want[k])));
  }
}

TEST(LwrPolicy, UsesOnlyTheDemonstrationsAtTheSamePosition) {
  std::vector<Demonstration> demos(4);
  demos[0].t = 0;
  demos[0].sensors = {0, 0};
  demos[0].correction = {1, 2, 3, 4};
  demos[1].t = 0;
  demos[1].sensors = {1, 1};
  demos[1].correction = {1, 2, 3, 4};
  demos[2].t = 2;
  demos[2].sensors = {0, 0};
  demos[2].correction = {-5, 0, 0, 0};
  demos[3].t = 2;
  demos[3].sensors = {1, -1};
  demos[3].correction = {-5, 0, 0, 0};
  const LwrPolicy policy(4, demos);
  EXPECT_EQ(policy.correction(0, {0.5, 0.2}).left_y_mm, 2);
  EXPECT_EQ(policy.correction(2, {0.5, 0.2}).left_x_mm, -5);
  EXPECT_TRUE(policy.correction(1, {0.5, 0.2}).is_zero()) << "no demonstrations at t = 1";
  EXPECT_TRUE(policy.correction(3, {0.0, 0.0}).is_zero());
  EXPECT_EQ(policy.correction(4, {0.5, 0.2}).left_y_mm, 2) << "t is taken mod T";
  EXPECT_EQ(policy.count_at(0), 2u);
  EXPECT_EQ(policy.count_at(1), 0u);
}

TEST(LwrPolicy, FarFromEveryDemonstrationItStillFollowsTheFormula) {
  std::vector<Demonstration> demos(3);
  demos[0].sensors = {0, 0};
  demos[0].correction.right_x_mm = 1;
  demos[1].sensors = {1, 0.5};
  demos[1].correction.right_x_mm = 2;
  demos[2].sensors = {-1, 0.2};
  demos[2].correction.right_x_mm = 3;
  const LwrPolicy policy(1, demos);
  // Thousands of standard deviations out: every exp(-distance) underflows in double, so the
  // reference is the same formula in long double.
  const std::array<double, 2> s{2000.0, 1000.0};
  EXPECT_TRUE(brute_force<double>(demos, 0, s).is_zero()) << "the case is meant to underflow";
  const FootCorrection c = policy.correction(0, s);
  EXPECT_NEAR(c.right_x_mm, brute_force<long double>(demos, 0, s).right_x_mm, 1e-9);
  EXPECT_GT(c.right_x_mm, 1.0);
  EXPECT_LT(c.right_x_mm, 3.0);
}

TEST(LwrPolicy, IdenticalReadingsAreRegularisedAndAveraged) {
  std::vector<Demonstration> demos(3);
  for (int i = 0; i < 3; ++i) {
    demos[i].sensors = {0.5, 0.5};
    demos[i].correction.left_x_mm = i;
  }
  const LwrPolicy policy(1, demos);
  EXPECT_TRUE(policy.regularised());
  EXPECT_NEAR(policy.correction(0, {0.5, 0.5}).left_x_mm, 1.0, 1e-12);
  EXPECT_NEAR(policy.correction(0, {3.0, -2.0}).left_x_mm, 1.0, 1e-12);
  // An empty policy answers zero everywhere.
  EXPECT_TRUE(LwrPolicy(5, {}).correction(3, {1, 1}).is_zero());
}

// The teacher's corrections as a line in the readings plus noise: C_left_x = 20 - 25 AccX,
// C_right_y = 4 AccY, at one cycle position, readings spread as demonstrations' are.
std::vector<Demonstration> linear_demonstrations(std::mt19937_64& rng, int n, double noise_mm) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Demonstration> out;
  for (int i = 0; i < n; ++i) {
    Demonstration d;
    d.sensors = {0.5 * normal(rng), 0.25 * normal(rng)};
    d.correction = {20 - 25 * d.sensors[0] + noise_mm * normal(rng), 0, 0,
                    4 * d.sensors[1] + noise_mm * normal(rng)};
    out.push_back(d);
  }
  return out;
}

// Weighted least squares written out in the raw readings: minimise sum d_i (C_i - a - B (S_i -
// S))^2 with the paper's weights; the estimate is a. (No slope penalty: the test's data spread.)
double brute_force_linear(const std::vector<Demonstration>& demos, const std::array<double, 2>& s,
                          int axis) {
  const LwrPolicy reference(1, demos);
  const Eigen::Matrix2d inv = reference.metric();
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (const auto& d : demos) {
    const Eigen::Vector2d q(d.sensors[0] - s[0], d.sensors[1] - s[1]);
    const double w = std::exp(-std::sqrt(q.dot(inv * q)));
    const Eigen::Vector3d u(1.0, q(0), q(1));
    A += w * u * u.transpose();
    r += w * d.correction.as_array()[static_cast<std::size_t>(axis)] * u;
  }
  return A.inverse().row(0).dot(r);
}

TEST(LwrPolicy, TheLocalLineMatchesWeightedLeastSquares) {
  std::mt19937_64 rng(11);
  const auto demos = linear_demonstrations(rng, 300, 2.0);
  const LwrPolicy policy(1, demos);
  for (const std::array<double, 2> s :
       {std::array<double, 2>{0.0, 0.0}, {0.4, -0.2}, {-0.6, 0.3}}) {
    const FootCorrection c = policy.linear_correction(0, s);
    EXPECT_NEAR(c.left_x_mm, brute_force_linear(demos, s, 0), 0.02) << s[0] << " " << s[1];
    EXPECT_NEAR(c.right_y_mm, brute_force_linear(demos, s, 3), 0.02) << s[0] << " " << s[1];
  }
}

TEST(LwrPolicy, TheLocalLineReachesTheTeachersCorrectionsWhereTheKernelAverageFallsShort) {
  std::mt19937_64 rng(3);
  const auto demos = linear_demonstrations(rng, 500, 0.0);
  const LwrPolicy policy(1, demos);
  double most = -INFINITY;
  for (const auto& d : demos) most = std::max(most, d.correction.left_x_mm);
  // At two standard deviations of AccX below the mean, the teacher gave 20 + 25 = 45 mm.
  const std::array<double, 2> s{-1.0, 0.0};
  const double average = policy.correction(0, s).left_x_mm;
  const double line = policy.linear_correction(0, s).left_x_mm;
  EXPECT_LT(average, 38.0) << "the kernel average is pulled toward the middle";
  EXPECT_NEAR(line, 45.0, 0.5);
  // Beyond every demonstration the line stops at the largest correction given.
  EXPECT_EQ(policy.linear_correction(0, {-5.0, 0.0}).left_x_mm, most);
  EXPECT_NEAR(policy.linear_correction(0, {0.2, 0.5}).right_y_mm, 2.0, 0.1);
}

TEST(LwrPolicy, TheLocalLineOfReadingsThatDoNotSpreadIsTheirAverage) {
  std::vector<Demonstration> demos(3);
  for (int i = 0; i < 3; ++i) {
    demos[i].sensors = {0.5, 0.5};
    demos[i].correction.left_x_mm = i;
  }
  const LwrPolicy policy(2, demos);
  EXPECT_NEAR(policy.linear_correction(0, {0.5, 0.5}).left_x_mm, 1.0, 1e-9);
  EXPECT_NEAR(policy.linear_correction(0, {3.0, -2.0}).left_x_mm, 1.0, 1e-5);
  EXPECT_TRUE(policy.linear_correction(1, {0.5, 0.5}).is_zero()) << "no demonstrations at t = 1";
  EXPECT_TRUE(policy.linear_correction(0, {NAN, 0.5}).is_zero());
}

TEST(LwrPolicy, RefusesDemonstrationsOutsideTheCycle) {
  std::vector<Demonstration> demos(1);
  demos[0].t = 5;
  EXPECT_THROW(LwrPolicy(5, demos), InputError);
  demos[0].t = 0;
  demos[0].sensors[0] = NAN;
  EXPECT_THROW(LwrPolicy(5, demos), InputError);
  EXPECT_THROW(LwrPolicy(0, {}), InputError);
}

TEST(LwrPolicy, PolicyDirectoryRoundTrip) {
  std::mt19937_64 rng(3);
  const auto demos = random_demonstrations(rng, 10, 120);
  const LwrPolicy policy(10, demos);
  const auto dir = testing::temp_dir("lwr-roundtrip") / "policy";
  save_policy_directory(dir, policy, {{"note", "test"}});
  EXPECT_TRUE(std::filesystem::exists(dir / "policy.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "demonstrations.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir.string() + ".tmp"));
  const nlohmann::json info = load_policy_info(dir);
  EXPECT_EQ(info["points"], 120);
  EXPECT_EQ(info["T"], 10);
  EXPECT_EQ(info["note"], "test");
  const LwrPolicy back = load_policy_directory(dir);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int q = 0; q < 50; ++q) {
    const std::array<double, 2> s{normal(rng), normal(rng)};
    EXPECT_EQ(back.correction(q, s).as_array(), policy.correction(q, s).as_array());
  }
  // Saving again replaces the directory whole.
  save_policy_directory(dir, LwrPolicy(10, {}));
  EXPECT_EQ(load_policy_directory(dir).demonstrations().size(), 0u);
}

TEST(LwrPolicy, BadPolicyDirectoriesAreNamed) {
  const auto base = testing::temp_dir("lwr-bad");
  EXPECT_THROW(load_policy_directory(base / "missing"), InputError);
  std::mt19937_64 rng(5);
  save_policy_directory(base / "p", LwrPolicy(4, random_demonstrations(rng, 4, 20)));
  // A truncated CSV: fewer rows than policy.json says.
  std::string csv = testing::read_file(base / "p" / "demonstrations.csv");
  csv.resize(csv.rfind('\n', csv.size() - 2) + 1);
  std::ofstream(base / "p" / "demonstrations.csv") << csv;
  try {
    load_policy_directory(base / "p");
    FAIL() << "accepted a truncated demonstrations.csv";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("policy.json"), std::string::npos) << e.what();
  }
  std::ofstream(base / "p" / "policy.json") << R"({"policy": "something else"})";
  EXPECT_THROW(load_policy_directory(base / "p"), InputError);
}

}  // namespace
}  // namespace gaitcoach
