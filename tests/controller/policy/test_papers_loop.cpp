// `closed-loop` with every addition off is Algorithm 1 of the RoboCup paper, step by step; each
// addition's option changes exactly what it names (docs/deviations.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/playback/playback.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/policy_factory.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr int kLoopT = 24;
constexpr int kWindow = 3;
constexpr double kDt = 0.02;

// Eight demonstrations at every cycle position, around the initial model's mean, each with a
// correction that depends on where its reading lies.
std::vector<Demonstration> demonstrations(const SensorModel& model) {
  std::vector<Demonstration> out;
  for (int t = 0; t < kLoopT; ++t) {
    const auto& mu = model.mean[static_cast<std::size_t>(t)];
    for (int i = 0; i < 8; ++i) {
      const double dx = 0.6 * std::sin(1.3 * i + t), dy = 0.5 * std::cos(0.7 * i - t);
      Demonstration d;
      d.t = t;
      d.sensors = {mu[kAccX] + dx, mu[kAccY] + dy};
      d.raw = d.sensors;
      d.correction = {-10 * dx, 5 * dy, 3 * dx + 1, -2 * dy + 0.1 * t};
      d.time_s = 0.02 * (t + kLoopT * i);
      out.push_back(d);
    }
  }
  return out;
}

// A scripted sensor stream: AccX and AccY wandering about the model, with bursts that take the
// running mean outside mu +- 3 sigma now and then.
std::vector<SensorFrame> stream(const SensorModel& model, int steps) {
  std::vector<SensorFrame> frames;
  for (int k = 0; k < steps; ++k) {
    SensorFrame f;
    f.time_s = kDt * k;
    const auto& mu = model.mean[static_cast<std::size_t>(k % kLoopT)];
    f.accelerometer_mps2 = {mu[kAccX] + 1.1 * std::sin(0.13 * k) + (k % 37 < 6 ? 2.2 : 0.0),
                            mu[kAccY] + 0.9 * std::cos(0.07 * k) - (k % 53 < 4 ? 2.0 : 0.0), 9.81};
    frames.push_back(f);
  }
  return frames;
}

// Algorithm 1 written out again, with each addition as a switch.
struct Reference {
  const WalkCycle* cycle = nullptr;
  const SensorModel* gate = nullptr;  // the initial sensory model
  std::function<FootCorrection(int, const std::array<double, 2>&)> correction;
  double K = 3.0;
  double sigma_floor = 0.0;  // none
  bool correction_start = false;
  double rate_mm_per_s = 0.0;  // none
};

struct Step {
  JointArray<double> command;
  bool corrected = false;
};

std::vector<Step> run_reference(const Reference& r, const std::vector<SensorFrame>& frames) {
  SensorSmoother smoother(kWindow);  // S(t) <- smooth(readSensors())
  CyclePlayer player(*r.cycle, kDt);
  long full_cycles = 0;
  std::array<double, 4> applied{};
  std::vector<Step> out;
  for (const SensorFrame& frame : frames) {
    const auto& S = smoother.add(sensor_channels(frame));
    const JointArray<double> wc = player.next(frame);
    const int t = player.position();
    bool may_correct = t >= 0;
    if (may_correct && r.correction_start) {
      may_correct = player.amplitude() >= 1.0 && ++full_cycles >= kWindow;
    }
    if (!may_correct) {
      out.push_back({wc, false});
      continue;
    }
    bool inside = true;  // mu_s(t) - K sigma_s(t) <= S_s(t) <= mu_s(t) + K sigma_s(t)
    for (SensorChannel c : {kAccX, kAccY}) {
      const double mu = r.gate->mean[static_cast<std::size_t>(t)][c];
      const double sigma = std::max(r.gate->sigma[static_cast<std::size_t>(t)][c], r.sigma_floor);
      inside = inside && mu - r.K * sigma <= S[c] && S[c] <= mu + r.K * sigma;
    }
    FootCorrection C = inside ? FootCorrection{} : r.correction(t, {S[kAccX], S[kAccY]});
    if (r.rate_mm_per_s > 0) {
      const auto wanted = C.as_array();
      for (std::size_t i = 0; i < 4; ++i) {
        applied[i] +=
            std::clamp(wanted[i] - applied[i], -r.rate_mm_per_s * kDt, r.rate_mm_per_s * kDt);
      }
      C = FootCorrection::from_array(applied);
    }
    // Pos += C; NextAction <- inverseKine(Pos)
    out.push_back(
        {C.is_zero() ? wc : apply_foot_correction(nao_kinematics(), wc, C), !C.is_zero()});
  }
  return out;
}

std::vector<Step> run_policy(const WalkPolicy& policy, const std::vector<SensorFrame>& frames) {
  auto controller = policy.start(kDt);
  std::vector<Step> out;
  long corrected = 0;
  for (const SensorFrame& frame : frames) {
    const JointCommand c = controller->step(frame);
    const long now = controller->corrected_cycles().value_or(0);
    out.push_back({c.position_rad, now > corrected});
    corrected = now;
  }
  return out;
}

// The largest difference of any joint at any step.
double max_difference(const std::vector<Step>& a, const std::vector<Step>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    for (std::size_t j = 0; j < a[k].command.size(); ++j) {
      d = std::max(d, std::abs(a[k].command[j] - b[k].command[j]));
    }
  }
  return d;
}

struct Fixture {
  Fixture() {
    cycle.cycle = testing::synthetic_walk_cycle(kLoopT, kDt);
    cycle.sensors = testing::synthetic_sensor_model(kLoopT, 0.5);
    SensorModel refitted = testing::synthetic_sensor_model(kLoopT, 0.35);
    for (auto& mu : refitted.mean) mu[kAccX] += 0.4;
    cycle.refitted_sensors = refitted;
    // A directory of each test's own: ctest runs the tests of one suite in parallel.
    dir = testing::temp_dir(std::string("papers_loop_") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name()) /
          "policy";
    lwr = std::make_shared<LwrPolicy>(kLoopT, demonstrations(cycle.sensors));
    save_policy_directory(dir, *lwr,
                          {{"smoothing_window", kWindow},
                           {"median_correction_speed_mm_per_s", 20.0},
                           {"selection", {{"rule", "cycles"}}}});
    frames = stream(cycle.sensors, 50 + 2 * kLoopT + 8 * kLoopT);
  }
  Reference papers() const {
    Reference r;
    r.cycle = &cycle.cycle;
    r.gate = &cycle.sensors;
    r.correction = [this](int t, const std::array<double, 2>& s) { return lwr->correction(t, s); };
    return r;
  }
  std::vector<Step> policy(const PolicyOptions& o, const std::string& name = "closed-loop") const {
    return run_policy(*make_policy(name, cycle, dir, o), frames);
  }
  CycleDirectory cycle;
  std::filesystem::path dir;
  std::shared_ptr<LwrPolicy> lwr;
  std::vector<SensorFrame> frames;
};

TEST(PapersLoop, ClosedLoopWithEveryAdditionOffIsAlgorithmOneStepByStep) {
  const Fixture f;
  const std::vector<Step> papers = run_reference(f.papers(), f.frames);
  const std::vector<Step> ours = f.policy({});
  EXPECT_LT(max_difference(papers, ours), 1e-12);
  int corrected = 0, first = -1;
  for (std::size_t k = 0; k < papers.size(); ++k) {
    EXPECT_EQ(papers[k].corrected, ours[k].corrected) << k;
    if (ours[k].corrected) {
      ++corrected;
      if (first < 0) first = static_cast<int>(k);
    }
  }
  // The gate opened on some steps and not on others, and the first correction came during the
  // swing's ramp, right after the start-up blend (50 control cycles).
  EXPECT_GT(corrected, 10);
  EXPECT_LT(corrected, static_cast<int>(papers.size()) - 100);
  EXPECT_GE(first, 50);
  EXPECT_LT(first, 50 + 2 * kLoopT);
  const auto described = make_policy("closed-loop", f.cycle, f.dir, {})->describe();
  for (const char* addition : {"correction_start", "refitted_gate", "sigma_floor",
                               "linear_local_model", "rate_limit", "gaussian_kernel"}) {
    ASSERT_TRUE(described["additions"].contains(addition)) << addition;
    EXPECT_EQ(described["additions"][addition], false) << addition;
  }
  EXPECT_EQ(described["kernel"], "exp(-mahalanobis distance)");
}

TEST(PapersLoop, EachAdditionChangesExactlyWhatItNames) {
  const Fixture f;
  const std::vector<Step> papers = run_reference(f.papers(), f.frames);
  struct Case {
    std::string name;
    PolicyOptions options;
    std::function<void(Reference&)> change;
  };
  const auto gaussian =
      std::make_shared<LwrPolicy>(kLoopT, demonstrations(f.cycle.sensors), LwrKernel{0.7});
  std::vector<Case> cases;
  {
    Case c{"correction_start", {}, [](Reference& r) { r.correction_start = true; }};
    c.options.correction_start = true;
    cases.push_back(c);
  }
  {
    Case c{"refitted_gate", {}, [&f](Reference& r) { r.gate = &*f.cycle.refitted_sensors; }};
    c.options.refitted_gate = true;
    cases.push_back(c);
  }
  {
    Case c{"sigma_floor", {}, [](Reference& r) { r.sigma_floor = 0.6; }};
    c.options.sigma_floor = 0.6;
    cases.push_back(c);
  }
  {
    Case c{"rate_limit", {}, [](Reference& r) { r.rate_mm_per_s = 30.0; }};
    c.options.max_correction_rate_mm_per_s = 30.0;
    cases.push_back(c);
  }
  {
    Case c{"linear_local_model", {}, [&f](Reference& r) {
             r.correction = [&f](int t, const std::array<double, 2>& s) {
               return f.lwr->linear_correction(t, s);
             };
           }};
    c.options.linear_local_model = true;
    cases.push_back(c);
  }
  {
    Case c{"gaussian_kernel", {}, [gaussian](Reference& r) {
             r.correction = [gaussian](int t, const std::array<double, 2>& s) {
               return gaussian->correction(t, s);
             };
           }};
    c.options.gaussian_bandwidth = 0.7;
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    Reference r = f.papers();
    c.change(r);
    const std::vector<Step> expected = run_reference(r, f.frames);
    const std::vector<Step> ours = f.policy(c.options);
    EXPECT_LT(max_difference(expected, ours), 1e-12) << c.name;
    EXPECT_GT(max_difference(papers, ours), 1e-6) << c.name << " changed nothing on this stream";
    const auto described = make_policy("closed-loop", f.cycle, f.dir, c.options)->describe();
    for (const auto& [name, on] : described["additions"].items()) {
      EXPECT_EQ(on != false, name == c.name) << c.name << ": " << name;
    }
  }
}

TEST(PapersLoop, TheNamedVariantsAreTheLoopWithTheirAddition) {
  const Fixture f;
  PolicyOptions rate;
  rate.max_correction_rate_mm_per_s = 20.0;  // the policy's median_correction_speed_mm_per_s
  EXPECT_LT(max_difference(f.policy({}, "closed-loop-limited"), f.policy(rate)), 1e-12);
  PolicyOptions linear;
  linear.linear_local_model = true;
  EXPECT_LT(max_difference(f.policy({}, "closed-loop-linear"), f.policy(linear)), 1e-12);
}

TEST(PapersLoop, AnAdditionAPolicyDoesNotHaveIsRefused) {
  const Fixture f;
  PolicyOptions o;
  o.refitted_gate = true;
  EXPECT_THROW(make_policy("open-loop", f.cycle, std::nullopt, o), InputError);
  CycleDirectory no_refit = f.cycle;
  no_refit.refitted_sensors.reset();
  EXPECT_THROW(make_policy("closed-loop", no_refit, f.dir, o), InputError);
  PolicyOptions eight;
  eight.hand_tuned.eight_joints = true;
  EXPECT_THROW(make_policy("closed-loop", f.cycle, f.dir, eight), InputError);
}

}  // namespace
}  // namespace gaitcoach
