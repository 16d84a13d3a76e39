#include "controller/policy/sensor_joint_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::synthetic_sensor_model;
using testing::synthetic_walk_cycle;

SensorFrame frame_with(double acc_x, double acc_y, double angle_x, double angle_y, double t_s) {
  SensorFrame f;
  f.time_s = t_s;
  f.accelerometer_mps2 = {acc_x, acc_y, 9.81};
  f.torso_angle_rad = {angle_x, angle_y};
  return f;
}

TEST(SensorJoint, AccelerometerIsQuantisedTo256LevelsOverPlusMinus2g) {
  const double g = kStandardGravity_mps2;
  EXPECT_EQ(quantize_accelerometer(-2 * g), 0);
  EXPECT_EQ(quantize_accelerometer(-5 * g), 0);
  EXPECT_EQ(quantize_accelerometer(2 * g - 1e-9), 255);
  EXPECT_EQ(quantize_accelerometer(7 * g), 255);
  EXPECT_EQ(quantize_accelerometer(0.0), 128);
  EXPECT_EQ(quantize_accelerometer(-1e-9), 127);
  for (int level = 0; level < kAccelerometerLevels; ++level) {
    EXPECT_EQ(quantize_accelerometer(accelerometer_level_mps2(level)), level);
  }
  EXPECT_NEAR(accelerometer_level_mps2(1) - accelerometer_level_mps2(0), 4 * g / 256, 1e-12);
}

TEST(SensorJoint, FitRecoversTheMeanAndSigmaOfEachLevel) {
  std::vector<SensorJointExample> demos;
  const double y100 = accelerometer_level_mps2(100), y150 = accelerometer_level_mps2(150);
  const double x120 = accelerometer_level_mps2(120);
  for (double c : {0.10, 0.20, 0.30}) demos.push_back({0, x120, y100, c, 0.01});
  for (double c : {-0.05, -0.05}) demos.push_back({1, x120 + 0.05, y150, c, 0.03});
  const SensorJointModel m = fit_sensor_joint_model(demos);
  EXPECT_EQ(m.points, 5u);
  const NormalFit& a = m.hip_roll.levels[100];
  EXPECT_EQ(a.count, 3u);
  EXPECT_NEAR(a.mean, 0.2, 1e-12);
  EXPECT_NEAR(a.sigma, std::sqrt(0.02 / 3), 1e-12);  // (0.1^2 + 0 + 0.1^2) / 3
  EXPECT_EQ(m.hip_roll.levels[150].count, 2u);
  EXPECT_NEAR(m.hip_roll.levels[150].mean, -0.05, 1e-12);
  EXPECT_NEAR(m.hip_roll.levels[150].sigma, 0.0, 1e-12);
  // AccX drives the hip pitch: all five in level 120, mean (3 x 0.01 + 2 x 0.03) / 5.
  EXPECT_EQ(m.hip_pitch.levels[120].count, 5u);
  EXPECT_NEAR(m.hip_pitch.levels[120].mean, 0.018, 1e-12);
  EXPECT_EQ(m.hip_pitch.sensor, kAccX);
  EXPECT_EQ(m.hip_roll.sensor, kAccY);
  // The correction is the level's mean; a level never corrected at gives none.
  EXPECT_NEAR(m.hip_roll.correction_rad(y100 + 0.01), 0.2, 1e-12);
  EXPECT_EQ(m.hip_roll.correction_rad(accelerometer_level_mps2(30)), 0.0);
  for (int level = 0; level < kAccelerometerLevels; ++level) {
    if (level != 100 && level != 150) {
      EXPECT_EQ(m.hip_roll.levels[level].count, 0u);
    }
  }
  demos.push_back({0, NAN, 0, 0, 0});
  EXPECT_THROW(fit_sensor_joint_model(demos), InputError);
}

TEST(SensorJoint, ModelJsonRoundTrip) {
  std::vector<SensorJointExample> demos{{0, 1.0, -2.0, 0.1, 0.2}, {0, 3.0, 4.0, -0.1, 0.0}};
  const SensorJointModel m = fit_sensor_joint_model(demos);
  const auto path = testing::temp_dir("sensor-joint-json") / "model.json";
  save_sensor_joint_model(path, m);
  const SensorJointModel back = load_sensor_joint_model(path);
  for (int level = 0; level < kAccelerometerLevels; ++level) {
    EXPECT_EQ(back.hip_roll.levels[level].mean, m.hip_roll.levels[level].mean);
    EXPECT_EQ(back.hip_pitch.levels[level].count, m.hip_pitch.levels[level].count);
  }
  EXPECT_THROW(sensor_joint_model_from_json(nlohmann::json::parse(R"({"policy": "lwr"})"), "x"),
               InputError);
}

TEST(SensorJoint, FootCorrectionsBecomeHipCorrectionsThroughIk) {
  const WalkCycle wc = synthetic_walk_cycle(10);
  Demonstration d;
  d.t = 4;
  d.sensors = {0.3, -0.7};
  d.correction.left_y_mm = 10.0;  // the left foot 10 mm outward
  const SensorJointExample j = sensor_joint_example_from_feet(nao_kinematics(), wc, d);
  EXPECT_EQ(j.t, 4);
  EXPECT_EQ(j.acc_x, 0.3);
  EXPECT_EQ(j.acc_y, -0.7);
  const double left_roll_change =
      apply_foot_correction(nao_kinematics(), wc.at(4), d.correction)[LHipRoll] -
      wc.at(4)[LHipRoll];
  EXPECT_GT(left_roll_change, 0.01);                                        // the left leg abducts
  EXPECT_NEAR(j.hip_roll_correction_rad, left_roll_change / 2, 1e-12);      // the right leg unmoved
  EXPECT_LT(std::abs(j.hip_pitch_correction_rad), 0.2 * left_roll_change);  // mostly roll
  d.correction = {10.0, 0.0, 10.0, 0.0};                                    // both feet forward
  EXPECT_LT(sensor_joint_example_from_feet(nao_kinematics(), wc, d).hip_pitch_correction_rad,
            -0.01);  // the hips flex
  d.t = 10;
  EXPECT_THROW(sensor_joint_example_from_feet(nao_kinematics(), wc, d), InputError);
}

SensorJointOptions no_ramp(int interval) {
  SensorJointOptions o;
  o.correction_interval = interval;
  o.smoothing_window = 1;
  o.player.blend_s = 0.1;
  o.player.ramp_cycles = 0.0;
  return o;
}

TEST(SensorJoint, PolicyAddsTheLevelMeansEveryCorrectionInterval) {
  const int T = 12;
  const WalkCycle wc = synthetic_walk_cycle(T);
  const double acc_y = accelerometer_level_mps2(140), acc_x = accelerometer_level_mps2(110);
  std::vector<SensorJointExample> demos{{0, acc_x, acc_y, 0.04, -0.03}};
  const SensorJointPolicy policy(wc, fit_sensor_joint_model(demos), no_ramp(3));
  auto controller = policy.start(wc.timestep_s);
  int corrected = 0;
  for (int k = 0; k < 5 + 2 * T; ++k) {
    const JointCommand c = controller->step(frame_with(acc_x, acc_y, 0, 0, 0.02 * k));
    const int t = controller->cycle_position();
    if (t < 0) continue;
    const bool on = t % 3 == 0;
    corrected += on;
    for (Joint j : {LHipRoll, RHipRoll}) {
      EXPECT_NEAR(c.position_rad[j], wc.at(t)[j] + (on ? 0.04 : 0.0), 1e-12) << t;
    }
    for (Joint j : {LHipPitch, RHipPitch}) {
      EXPECT_NEAR(c.position_rad[j], wc.at(t)[j] + (on ? -0.03 : 0.0), 1e-12) << t;
    }
    EXPECT_NEAR(c.position_rad[LKneePitch], wc.at(t)[LKneePitch], 1e-12);
  }
  EXPECT_EQ(corrected, 8);
  EXPECT_THROW(SensorJointPolicy(wc, SensorJointModel{}, no_ramp(0)), InputError);
}

TEST(HandTuned, CorrectionsAreAXPlusBOnTheTorsoAnglesToBothHipsRollAndPitch) {
  HandTunedGains g;
  g.hip_roll = {0.5, 0.01};
  g.ankle_roll = {-0.2, 0.0};
  g.hip_pitch = {0.3, -0.02};
  g.ankle_pitch = {0.1, 0.005};
  // The AAMAS paper's loop: the hips' roll and pitch on both sides, nothing else.
  const JointArray<double> hips = hand_tuned_corrections(g, {0.1, -0.2});
  for (Joint j : {LHipRoll, RHipRoll}) EXPECT_DOUBLE_EQ(hips[j], 0.5 * 0.1 + 0.01);
  for (Joint j : {LHipPitch, RHipPitch}) EXPECT_DOUBLE_EQ(hips[j], 0.3 * -0.2 - 0.02);
  for (std::size_t j = 0; j < hips.size(); ++j) {
    const Joint joint = static_cast<Joint>(j);
    if (joint == LHipRoll || joint == RHipRoll || joint == LHipPitch || joint == RHipPitch)
      continue;
    EXPECT_EQ(hips[j], 0.0) << joint_name(joint);
  }
  // The eight-joint option adds the ankles.
  g.eight_joints = true;
  const JointArray<double> C = hand_tuned_corrections(g, {0.1, -0.2});
  EXPECT_DOUBLE_EQ(C[LHipRoll], 0.5 * 0.1 + 0.01);
  EXPECT_DOUBLE_EQ(C[RHipRoll], 0.5 * 0.1 + 0.01);
  EXPECT_DOUBLE_EQ(C[LAnkleRoll], -0.2 * 0.1);
  EXPECT_DOUBLE_EQ(C[RAnkleRoll], -0.2 * 0.1);
  EXPECT_DOUBLE_EQ(C[LHipPitch], 0.3 * -0.2 - 0.02);
  EXPECT_DOUBLE_EQ(C[RHipPitch], 0.3 * -0.2 - 0.02);
  EXPECT_DOUBLE_EQ(C[LAnklePitch], 0.1 * -0.2 + 0.005);
  EXPECT_DOUBLE_EQ(C[RAnklePitch], 0.1 * -0.2 + 0.005);
  for (Joint j : {LKneePitch, RKneePitch, LShoulderRoll, HeadYaw, LHipYawPitch}) {
    EXPECT_EQ(C[j], 0.0);
  }
}

TEST(HandTuned, CentredGainsGiveNoCorrectionAtTheMeanTorsoAngles) {
  const SensorModel model = synthetic_sensor_model(8);
  const HandTunedGains g = centred_on(HandTunedGains{}, model);
  double roll = 0, pitch = 0;
  for (const auto& mu : model.mean) {
    roll += mu[kAngleX] / 8;
    pitch += mu[kAngleY] / 8;
  }
  const JointArray<double> C = hand_tuned_corrections(g, {roll, pitch});
  for (double c : C) EXPECT_NEAR(c, 0.0, 1e-15);
  EXPECT_GT(g.hip_pitch.a, 0.0) << "positive A pushes a forward lean back";
}

TEST(HandTuned, PolicyAddsTheCorrectionsToTheCycle) {
  const WalkCycle wc = synthetic_walk_cycle(10);
  HandTunedOptions o;
  o.smoothing_window = 1;
  o.player.blend_s = 0.1;
  o.player.ramp_cycles = 0.0;
  const HandTunedGains g;
  const HandTunedPolicy policy(wc, g, o);
  auto controller = policy.start(wc.timestep_s);
  for (int k = 0; k < 30; ++k) {
    const JointCommand c = controller->step(frame_with(0, 0, 0.05, 0.1, 0.02 * k));
    const int t = controller->cycle_position();
    if (t < 0) continue;
    const JointArray<double> C = hand_tuned_corrections(g, {0.05, 0.1});
    for (Joint j : {LHipRoll, RAnkleRoll, LHipPitch, RAnklePitch, LKneePitch}) {
      EXPECT_NEAR(c.position_rad[j], wc.at(t)[j] + C[j], 1e-12);
    }
  }
  HandTunedGains bad;
  bad.hip_pitch.a = NAN;
  EXPECT_THROW(HandTunedPolicy(wc, bad), InputError);
}

TEST(SensorJoint, AHipDemonstrationIsAnExampleOfTheMeanOfTheTwoLegs) {
  HipDemonstration d;
  d.t = 7;
  d.sensors = {1.5, -0.5};
  d.correction = {0.02, -0.04, 0.06, -0.08};
  const SensorJointExample j = sensor_joint_example(d);
  EXPECT_EQ(j.t, 7);
  EXPECT_EQ(j.acc_x, 1.5);
  EXPECT_EQ(j.acc_y, -0.5);
  EXPECT_DOUBLE_EQ(j.hip_roll_correction_rad, 0.04);
  EXPECT_DOUBLE_EQ(j.hip_pitch_correction_rad, -0.06);
}

}  // namespace
}  // namespace gaitcoach
