#include "controller/policy/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "controller/walk/gait_common.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::synthetic_sensor_model;
using testing::synthetic_walk_cycle;

// ---- the anomaly gate ----

TEST(AnomalyGate, FiresOutsideMuPlusMinusKSigmaOfTheGatedChannels) {
  const SensorModel model = synthetic_sensor_model(10, 0.5);  // sigma 0.5: band mu +- 1.5
  const AnomalyGate gate(model);
  for (int t = 0; t < 10; ++t) {
    auto s = model.mean[static_cast<std::size_t>(t)];
    EXPECT_FALSE(gate.anomalous(t, s));
    for (SensorChannel c : {kAccX, kAccY}) {
      for (double sign : {-1.0, 1.0}) {
        auto x = s;
        x[c] += sign * 1.49;
        EXPECT_FALSE(gate.anomalous(t, x)) << t;
        x[c] = s[c] + sign * 1.51;
        EXPECT_TRUE(gate.anomalous(t, x)) << t;
      }
    }
    // Channels the gate does not watch never fire it.
    auto other = s;
    other[kAccZ] += 100;
    other[kAngleX] -= 100;
    EXPECT_FALSE(gate.anomalous(t, other));
  }
  // The band belongs to its own timestep; t wraps mod T.
  auto s3 = model.mean[3];
  s3[kAccX] += 1.4;  // mu(0) is 0.15 lower than mu(3)
  EXPECT_FALSE(gate.anomalous(3, s3));
  EXPECT_TRUE(gate.anomalous(0, s3));
  EXPECT_FALSE(gate.anomalous(13, s3));
  EXPECT_FALSE(gate.anomalous(-7, s3));
  auto nan = s3;
  nan[kAccY] = NAN;
  EXPECT_TRUE(gate.anomalous(3, nan));
}

TEST(AnomalyGate, KAndTheChannelsAreConfigurable) {
  const SensorModel model = synthetic_sensor_model(4, 0.5);
  const AnomalyGate k1(model, 1.0, {kAngleX});
  auto s = model.mean[2];
  s[kAngleX] += 0.6;
  EXPECT_TRUE(k1.anomalous(2, s));
  EXPECT_FALSE(AnomalyGate(model, 3.0, {kAngleX}).anomalous(2, s));
  s[kAngleX] = model.mean[2][kAngleX];
  s[kAccX] += 10;
  EXPECT_FALSE(k1.anomalous(2, s));
  EXPECT_THROW(AnomalyGate(model, 0.0), InputError);
  EXPECT_THROW(AnomalyGate(model, 3.0, {}), InputError);
  EXPECT_THROW(AnomalyGate(SensorModel{}), InputError);
}

TEST(AnomalyGate, TheSigmaFloorIsAnOptionWithoutItTheGateFiresOnAnyDeviation) {
  const SensorModel model = synthetic_sensor_model(4, 0.0);
  // The paper's gate: no floor, a zero sigma is a band of zero width.
  const AnomalyGate papers(model);
  auto s = model.mean[1];
  EXPECT_FALSE(papers.anomalous(1, s));
  s[kAccX] += 1e-9;
  EXPECT_TRUE(papers.anomalous(1, s));
  // With the floor at the accelerometer's noise: band mu +- 0.06.
  const AnomalyGate gate(model, 3.0, {kAccX, kAccY}, AnomalyGate::kAccelerometerNoiseSigma);
  s[kAccX] += 0.05;
  EXPECT_FALSE(gate.anomalous(1, s));
  s[kAccX] += 0.02;
  EXPECT_TRUE(gate.anomalous(1, s));
  const auto band = gate.band(1, kAccY);
  EXPECT_DOUBLE_EQ(band[1] - band[0], 6 * AnomalyGate::kAccelerometerNoiseSigma);
}

// ---- FK / IK of Algorithm 1 ----

TEST(ClosedLoop, ForwardKinePlusCInverseKineIsApplyFootCorrection) {
  const WalkCycle wc = synthetic_walk_cycle();
  const NaoKinematics& kin = nao_kinematics();
  const FootCorrection C{4.0, -3.0, -2.5, 6.0};
  for (int t = 0; t < wc.T(); ++t) {
    FeetPositions pos = forwardKine(kin, wc.at(t));
    add_correction(pos, C);
    const auto ours = inverseKine(kin, pos, wc.at(t));
    const auto reference = apply_foot_correction(kin, wc.at(t), C);
    for (std::size_t j = 0; j < ours.size(); ++j) EXPECT_NEAR(ours[j], reference[j], 1e-12);
  }
}

// ---- Algorithm 1 with a stub correction function ----

// Returns a correction that depends on t and S, and records every call.
class StubCorrection : public CorrectionFunction {
 public:
  FootCorrection correction(int t, const std::array<double, 2>& s) const override {
    std::lock_guard lock(mutex_);
    calls.push_back({t, s});
    return expected(t, s);
  }
  static FootCorrection expected(int t, const std::array<double, 2>& s) {
    return {1.0 + 0.2 * t, -2.0, 0.5 * s[0], 0.25 * s[1]};
  }
  struct Call {
    int t;
    std::array<double, 2> s;
  };
  mutable std::vector<Call> calls;

 private:
  mutable std::mutex mutex_;
};

SensorFrame frame_of_channels(const std::array<double, kSensorChannelCount>& channels,
                              double time_s) {
  SensorFrame f;
  f.time_s = time_s;
  for (int k = 0; k < 3; ++k) {
    f.accelerometer_mps2[k] = channels[kAccX + k];
    f.gyroscope_radps[k] = channels[kGyroX + k];
  }
  f.torso_angle_rad = {channels[kAngleX], channels[kAngleY]};
  for (int k = 0; k < kFsrCount; ++k) f.fsr_kg[k] = channels[kFsrLFL + k];
  return f;
}

ClosedLoopOptions test_options(int smoothing_window) {
  ClosedLoopOptions o;
  o.smoothing_window = smoothing_window;
  o.player.blend_s = 0.1;  // 5 control cycles at 20 ms
  o.player.ramp_cycles = 0.0;
  return o;
}

TEST(ClosedLoop, AppliesExactlyTheGatedCorrections) {
  const int T = 24;
  const WalkCycle wc = synthetic_walk_cycle(T);
  const SensorModel model = synthetic_sensor_model(T, 0.5);
  const auto stub = std::make_shared<StubCorrection>();
  const ClosedLoopPolicy policy(wc, model, stub, test_options(1));
  auto controller = policy.start_closed_loop(wc.timestep_s);
  const int blend_steps = 5;
  int fired = 0;
  for (int k = 0; k < blend_steps + 3 * T; ++k) {
    const int t = k < blend_steps ? -1 : (k - blend_steps) % T;
    // Sensors on the stable walk's mean, pushed 4 sigma off on AccY at every 7th cycle (and
    // during the blend from standing, where nothing may be corrected).
    auto channels = model.mean[static_cast<std::size_t>(std::max(t, 0))];
    const bool spike = k % 7 == 3;
    if (spike) channels[kAccY] += 2.0;
    const JointCommand command = controller->step(frame_of_channels(channels, 0.02 * k));
    ASSERT_EQ(controller->cycle_position(), t) << k;
    EXPECT_EQ(command.stiffness[LKneePitch], 1.0);
    if (t < 0) {
      EXPECT_FALSE(controller->gate_fired());
      continue;
    }
    EXPECT_EQ(controller->gate_fired(), spike) << k;
    JointArray<double> expected = wc.at(t);
    if (spike) {
      ++fired;
      const FootCorrection C = StubCorrection::expected(t, {channels[kAccX], channels[kAccY]});
      expected = apply_foot_correction(nao_kinematics(), wc.at(t), C);
      EXPECT_EQ(controller->last_correction().as_array(), C.as_array());
      EXPECT_GT(std::abs(expected[LHipRoll] - wc.at(t)[LHipRoll]), 1e-4) << "visible correction";
    } else {
      EXPECT_TRUE(controller->last_correction().is_zero());
    }
    for (std::size_t j = 0; j < expected.size(); ++j) {
      EXPECT_NEAR(command.position_rad[j], expected[j], 1e-12) << k << " " << joint_name(Joint(j));
    }
  }
  EXPECT_GT(fired, 5);
  EXPECT_EQ(static_cast<int>(stub->calls.size()), fired) << "correction() only when gated";
  EXPECT_EQ(controller->corrections_applied(), fired);
  EXPECT_EQ(controller->corrected_cycles(), std::optional<long>(fired));
}

TEST(ClosedLoop, ARateLimitMakesTheGatedCorrectionComeAndGoGradually) {
  const int T = 24;
  const WalkCycle wc = synthetic_walk_cycle(T);
  const SensorModel model = synthetic_sensor_model(T, 0.5);
  const auto stub = std::make_shared<StubCorrection>();
  ClosedLoopOptions options = test_options(1);
  options.max_correction_rate_mm_per_s = 50.0;  // 1 mm per 20 ms control cycle
  const ClosedLoopPolicy policy(wc, model, stub, options, "closed-loop-limited");
  EXPECT_EQ(policy.name(), "closed-loop-limited");
  EXPECT_EQ(policy.describe()["max_correction_rate_mm_per_s"], 50.0);
  auto controller = policy.start_closed_loop(wc.timestep_s);
  const int blend_steps = 5;
  // The gate open for 10 cycles (AccY 4 sigma off), then closed.
  std::array<double, 4> previous{};
  for (int k = 0; k < blend_steps + 2 * T; ++k) {
    const int t = k < blend_steps ? -1 : (k - blend_steps) % T;
    auto channels = model.mean[static_cast<std::size_t>(std::max(t, 0))];
    const bool open = k >= blend_steps && k < blend_steps + 10;
    if (open) channels[kAccY] += 2.0;
    const JointCommand command = controller->step(frame_of_channels(channels, 0.02 * k));
    if (t < 0) continue;
    EXPECT_EQ(controller->gate_fired(), open) << k;
    const auto applied = controller->last_correction().as_array();
    const auto wanted =
        open ? StubCorrection::expected(t, {channels[kAccX], channels[kAccY]}).as_array()
             : std::array<double, 4>{};
    for (std::size_t i = 0; i < 4; ++i) {
      // Toward what the gate asks for, by at most 1 mm a cycle.
      EXPECT_LE(std::abs(applied[i] - previous[i]), 1.0 + 1e-12) << k << " " << i;
      if (std::abs(wanted[i] - previous[i]) <= 1.0) {
        EXPECT_NEAR(applied[i], wanted[i], 1e-12) << k << " " << i;
      } else {
        EXPECT_NEAR(std::abs(applied[i] - previous[i]), 1.0, 1e-12) << k << " " << i;
      }
    }
    const JointArray<double> expected =
        apply_foot_correction(nao_kinematics(), wc.at(t), FootCorrection::from_array(applied));
    for (std::size_t j = 0; j < expected.size(); ++j) {
      EXPECT_NEAR(command.position_rad[j], expected[j], 1e-12) << k;
    }
    previous = applied;
  }
  // Long after the gate closed, nothing is left.
  EXPECT_TRUE(controller->last_correction().is_zero());
  options.max_correction_rate_mm_per_s = -1.0;
  EXPECT_THROW(ClosedLoopPolicy(wc, model, stub, options), InputError);
}

TEST(ClosedLoop, TheCorrectionSeesTheRunningMeanOfTheLastNReadings) {
  const int T = 12;
  const WalkCycle wc = synthetic_walk_cycle(T);
  const SensorModel model = synthetic_sensor_model(T, 0.01);  // fires on everything below
  const auto stub = std::make_shared<StubCorrection>();
  ClosedLoopOptions options = test_options(3);
  options.correction_start = true;  // so that every correction's S holds three cycle readings
  const ClosedLoopPolicy policy(wc, model, stub, options);
  auto controller = policy.start_closed_loop(wc.timestep_s);
  std::vector<std::array<double, 2>> readings;
  int playing = 0;
  for (int k = 0; k < 30; ++k) {
    std::array<double, kSensorChannelCount> channels{};
    channels[kAccX] = 5.0 + std::sin(0.7 * k);
    channels[kAccY] = -3.0 + 0.1 * k;
    readings.push_back({channels[kAccX], channels[kAccY]});
    controller->step(frame_of_channels(channels, 0.02 * k));
    if (controller->cycle_position() < 0) continue;
    // The first two cycles of the full cycle: S still holds a reading from the blend.
    if (++playing < 3) {
      EXPECT_TRUE(stub->calls.empty()) << k;
      continue;
    }
    ASSERT_FALSE(stub->calls.empty());
    const auto& call = stub->calls.back();
    EXPECT_EQ(call.t, controller->cycle_position());
    for (int c = 0; c < 2; ++c) {
      const double mean = (readings[k][c] + readings[k - 1][c] + readings[k - 2][c]) / 3;
      EXPECT_NEAR(call.s[c], mean, 1e-12);
    }
  }
}

// A closed loop on a T = 10 cycle fed AccX far off its model, so that its gate fires whenever
// it may: how many times it has asked for a correction after each control cycle.
struct FarOffLoop {
  explicit FarOffLoop(const ClosedLoopOptions& options)
      : policy(wc, model, stub, options), controller(policy.start_closed_loop(wc.timestep_s)) {}
  // Runs the control cycles up to (not including) `end`; the correction calls so far.
  std::size_t run_to(int end) {
    std::array<double, kSensorChannelCount> far{};
    far[kAccX] = 50.0;
    for (; k < end; ++k) controller->step(frame_of_channels(far, 0.02 * k));
    return stub->calls.size();
  }
  WalkCycle wc = synthetic_walk_cycle(10);
  SensorModel model = synthetic_sensor_model(10, 0.01);
  std::shared_ptr<StubCorrection> stub = std::make_shared<StubCorrection>();
  ClosedLoopPolicy policy;
  std::unique_ptr<ClosedLoopController> controller;
  int k = 0;
};

TEST(ClosedLoop, NothingIsCorrectedWhileBlendingInFromStanding) {
  ClosedLoopOptions o = test_options(1);
  o.player.ramp_cycles = 2.0;  // 20 cycles of growing swing after the 5 of blending
  // The paper's loop: from the first cycle position after the blend, while the swing grows.
  FarOffLoop papers(o);
  EXPECT_EQ(papers.run_to(5), 0u);
  EXPECT_EQ(papers.run_to(6), 1u);
  // CorrectionStart: not until the swing is full.
  o.correction_start = true;
  FarOffLoop loop(o);
  EXPECT_EQ(loop.run_to(24), 0u);
  EXPECT_GE(loop.run_to(36), 10u);
}

TEST(ClosedLoop, CorrectionStartWaitsUntilTheRunningMeanHoldsOnlyTheFullCycle) {
  ClosedLoopOptions o = test_options(8);  // 5 cycles of blending, no ramp, S over 8
  o.correction_start = true;
  FarOffLoop loop(o);
  // Blending (5) and the first 7 cycles at full swing: S still holds a blending reading.
  EXPECT_EQ(loop.run_to(12), 0u);
  EXPECT_EQ(loop.controller->corrected_cycles(), std::optional<long>(0));
  EXPECT_EQ(loop.run_to(13), 1u);
  // Without it (the paper's): from the first cycle position on.
  o.correction_start = false;
  FarOffLoop eager(o);
  EXPECT_EQ(eager.run_to(6), 1u);
}

TEST(ClosedLoop, RunsAtAnotherControlRate) {
  const int T = 20;
  const WalkCycle wc = synthetic_walk_cycle(T);
  const SensorModel model = synthetic_sensor_model(T, 0.5);
  const auto stub = std::make_shared<StubCorrection>();
  const ClosedLoopPolicy policy(wc, model, stub, test_options(5));
  auto controller = policy.start(0.012);  // LoLA's 12 ms
  for (int k = 0; k < 200; ++k) {
    auto channels = model.mean[0];
    channels[kAccX] += k % 50 < 10 ? 3.0 : 0.0;
    const JointCommand c = controller->step(frame_of_channels(channels, 0.012 * k));
    for (double q : c.position_rad) ASSERT_TRUE(std::isfinite(q));
    EXPECT_LT(controller->cycle_position(), T);
  }
  EXPECT_FALSE(stub->calls.empty());
  for (const auto& call : stub->calls) {
    EXPECT_GE(call.t, 0);
    EXPECT_LT(call.t, T);
  }
}

TEST(ClosedLoop, PolicyRefusesMismatchedInputs) {
  const WalkCycle wc = synthetic_walk_cycle(10);
  const auto stub = std::make_shared<StubCorrection>();
  EXPECT_THROW(ClosedLoopPolicy(wc, synthetic_sensor_model(11), stub), InputError);
  EXPECT_THROW(ClosedLoopPolicy(wc, synthetic_sensor_model(10), nullptr), InputError);
  EXPECT_THROW(ClosedLoopPolicy(wc, synthetic_sensor_model(10), stub, -1.0), InputError);
  const ClosedLoopPolicy ok(wc, synthetic_sensor_model(10), stub);
  EXPECT_EQ(ok.name(), "closed-loop");
  EXPECT_EQ(ok.describe()["K"], 3.0);
}

}  // namespace
}  // namespace gaitcoach
