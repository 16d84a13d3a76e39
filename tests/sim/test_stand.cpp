// The Bullet Nao standing on carpet: what a user of the simulation notices first.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

#include "robot/joints.hpp"
#include "robot/model.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kGravity_mps2 = 9.81;

SimConfig quiet_config() {
  SimConfig c;
  c.noise.enabled = false;
  return c;
}

// Per control cycle: what the robot reported and what happened.
struct Sample {
  SensorFrame frame;
  GroundTruth truth;
};

// Runs `seconds` of control cycles holding `command`; every cycle is one read() and one write().
std::vector<Sample> stand_for(SimRobot& robot, const JointCommand& command, double seconds) {
  std::vector<Sample> out;
  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  for (long k = 0; k < cycles; ++k) {
    Sample s;
    s.frame = robot.read();
    robot.write(command);
    s.truth = robot.ground_truth();
    out.push_back(s);
  }
  return out;
}

bool any_fall(const std::vector<Sample>& samples) {
  return std::any_of(samples.begin(), samples.end(),
                     [](const Sample& s) { return s.truth.fallen; });
}

std::vector<Sample> after(const std::vector<Sample>& samples, double from_s) {
  std::vector<Sample> out;
  std::copy_if(samples.begin(), samples.end(), std::back_inserter(out),
               [from_s](const Sample& s) { return s.frame.time_s >= from_s; });
  return out;
}

double fsr_total_kg(const SensorFrame& f) {
  return std::accumulate(f.fsr_kg.begin(), f.fsr_kg.end(), 0.0);
}

// One 10 s stand of gaitcoach's Nao with the noise off, shared by the tests that look at it.
class StandTenSeconds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new SimRobot(builtin_nao_model(), quiet_config());
    samples_ = new std::vector<Sample>(stand_for(*robot_, testing::standing_command(), 10.0));
  }
  static void TearDownTestSuite() {
    delete samples_;
    delete robot_;
  }
  static SimRobot* robot_;
  static std::vector<Sample>* samples_;
};
SimRobot* StandTenSeconds::robot_ = nullptr;
std::vector<Sample>* StandTenSeconds::samples_ = nullptr;

TEST_F(StandTenSeconds, DoesNotFall) {
  ASSERT_FALSE(samples_->empty());
  EXPECT_FALSE(any_fall(*samples_));
  EXPECT_NEAR(samples_->back().frame.time_s, 10.0, 0.021);
  // Torso upright: well inside the 50 degree fall threshold.
  for (const auto& s : after(*samples_, 2.0)) {
    EXPECT_LT(std::abs(s.truth.torso_roll_rad), 0.05) << "t = " << s.frame.time_s;
    EXPECT_LT(std::abs(s.truth.torso_pitch_rad), 0.1) << "t = " << s.frame.time_s;
  }
}

TEST_F(StandTenSeconds, TorsoHeightIsSteadyOverTheLastEightSeconds) {
  const auto settled = after(*samples_, 2.0);
  ASSERT_FALSE(settled.empty());
  double lo = 1e9, hi = -1e9;
  for (const auto& s : settled) {
    lo = std::min(lo, s.truth.torso_position_m.z());
    hi = std::max(hi, s.truth.torso_position_m.z());
  }
  EXPECT_LT(hi - lo, 0.005) << "torso height " << lo << " .. " << hi << " m";
  // Bent knees: the torso stands below its straight-leg height (0.333 m of leg) but well above
  // the fall threshold.
  EXPECT_GT(lo, 0.25);
  EXPECT_LT(hi, 0.34);
}

TEST_F(StandTenSeconds, StaysWhereItWasPut) {
  const Eigen::Vector3d start = after(*samples_, 2.0).front().truth.torso_position_m;
  const Eigen::Vector3d end = samples_->back().truth.torso_position_m;
  EXPECT_LT((end - start).head<2>().norm(), 0.005) << "drifted " << (end - start).transpose();
}

TEST_F(StandTenSeconds, BothFeetCarryTheRobotsWeightOnTheFsrs) {
  const double mass_kg = robot_->total_mass_kg();
  EXPECT_NEAR(mass_kg, builtin_nao_model().total_mass_kg(), 1e-9);
  for (const auto& s : after(*samples_, 2.0)) {
    EXPECT_NEAR(fsr_total_kg(s.frame), mass_kg, 0.1 * mass_kg) << "t = " << s.frame.time_s;
    EXPECT_TRUE(s.truth.left_contact && s.truth.right_contact) << "t = " << s.frame.time_s;
    const double left_kg = s.frame.fsr_kg[LFsrFL] + s.frame.fsr_kg[LFsrFR] +
                           s.frame.fsr_kg[LFsrRL] + s.frame.fsr_kg[LFsrRR];
    // Symmetric posture, symmetric robot: each foot carries about half.
    EXPECT_NEAR(left_kg / fsr_total_kg(s.frame), 0.5, 0.1) << "t = " << s.frame.time_s;
  }
}

TEST_F(StandTenSeconds, AccelerometerReadsGravityUpright) {
  for (const auto& s : after(*samples_, 2.0)) {
    const auto& a = s.frame.accelerometer_mps2;
    EXPECT_NEAR(a[0], 0.0, 0.3) << "t = " << s.frame.time_s;
    EXPECT_NEAR(a[1], 0.0, 0.3) << "t = " << s.frame.time_s;
    EXPECT_NEAR(a[2], kGravity_mps2, 0.1) << "t = " << s.frame.time_s;
    EXPECT_LT(std::abs(s.frame.gyroscope_radps[0]) + std::abs(s.frame.gyroscope_radps[1]) +
                  std::abs(s.frame.gyroscope_radps[2]),
              0.05)
        << "t = " << s.frame.time_s;
  }
}

TEST_F(StandTenSeconds, JointsHoldTheCommandedPosture) {
  const auto posture = SimRobot::standing_posture();
  const GroundTruth& last = samples_->back().truth;
  for (const auto& info : joint_table()) {
    if (info.joint == LHand || info.joint == RHand) continue;
    // Standing loads the legs: a stiff servo gives under load by at most a few hundredths.
    EXPECT_NEAR(last.joint_position_rad[info.joint], posture[info.joint], 0.05) << info.name;
  }
}

TEST(Stand, SameSeedGivesTheSameStateAfterFiveSeconds) {
  SimConfig config;  // noise on: the seed must drive it
  config.seed = 7;
  SimRobot a(builtin_nao_model(), config);
  SimRobot b(builtin_nao_model(), config);
  const auto ra = stand_for(a, testing::standing_command(), 5.0);
  const auto rb = stand_for(b, testing::standing_command(), 5.0);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  EXPECT_EQ(a.physics_steps(), b.physics_steps());
  ASSERT_EQ(ra.size(), rb.size());
  EXPECT_EQ(ra.back().frame.accelerometer_mps2, rb.back().frame.accelerometer_mps2);
  EXPECT_EQ(ra.back().frame.fsr_kg, rb.back().frame.fsr_kg);
  EXPECT_EQ(ra.back().frame.joint_position_rad, rb.back().frame.joint_position_rad);
}

TEST(Stand, DifferentSeedsGiveDifferentSensorNoise) {
  SimConfig config;
  config.seed = 1;
  SimRobot a(builtin_nao_model(), config);
  config.seed = 2;
  SimRobot b(builtin_nao_model(), config);
  const auto ra = stand_for(a, testing::standing_command(), 0.2);
  const auto rb = stand_for(b, testing::standing_command(), 0.2);
  ASSERT_EQ(ra.size(), rb.size());
  int differing = 0;
  for (std::size_t k = 0; k < ra.size(); ++k) {
    if (ra[k].frame.accelerometer_mps2 != rb[k].frame.accelerometer_mps2 &&
        ra[k].frame.gyroscope_radps != rb[k].frame.gyroscope_radps) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, static_cast<int>(ra.size()));
}

TEST(Stand, NoiseOffGivesTheSameReadingsWhateverTheSeed) {
  SimConfig config = quiet_config();
  config.seed = 1;
  SimRobot a(builtin_nao_model(), config);
  config.seed = 99;
  SimRobot b(builtin_nao_model(), config);
  const auto ra = stand_for(a, testing::standing_command(), 0.2);
  const auto rb = stand_for(b, testing::standing_command(), 0.2);
  EXPECT_EQ(ra.back().frame.accelerometer_mps2, rb.back().frame.accelerometer_mps2);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(Stand, OfficialUrdfWithPrimitivesStandsFiveSeconds) {
  const auto path = testing::shared_dir() / "reference/nao_description_v50.urdf";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no official URDF at " << path;
  LoadOptions options;
  options.collision = CollisionMode::kPrimitives;
  const RobotModel model = load_urdf_file(path, options);
  SimRobot robot(model, quiet_config());
  const auto samples = stand_for(robot, testing::standing_command(), 5.0);
  EXPECT_FALSE(any_fall(samples));
  EXPECT_NEAR(robot.total_mass_kg(), 5.3054, 0.01);
  const double height_m = samples.back().truth.torso_position_m.z();
  EXPECT_GT(height_m, 0.25);
  EXPECT_NEAR(fsr_total_kg(samples.back().frame), robot.total_mass_kg(),
              0.1 * robot.total_mass_kg());
}

// Moving the one HipYawPitch motor turns the two feet against each other about the vertical
// (the tilted axes' yaw parts have opposite signs). On a slippery floor the feet turn freely and
// the coupling shows.
TEST(Stand, RHipYawPitchFollowsLHipYawPitch) {
  SimConfig config = quiet_config();
  config.floor.friction = 0.05;
  config.floor.spinning_friction = 0.0;
  SimRobot robot(builtin_nao_model(), config);
  JointCommand command = testing::standing_command();
  stand_for(robot, command, 0.5);
  command.position_rad[LHipYawPitch] = -0.3;
  command.position_rad[RHipYawPitch] = 0.4;  // ignored: one motor drives both
  const auto samples = stand_for(robot, command, 1.5);
  for (const auto& s : samples) {
    const auto& q = s.truth.joint_position_rad;
    ASSERT_NEAR(q[RHipYawPitch], q[LHipYawPitch], 0.01) << "t = " << s.frame.time_s;
  }
  const auto& q = samples.back().truth.joint_position_rad;
  EXPECT_NEAR(q[LHipYawPitch], -0.3, 0.03);
  EXPECT_FALSE(any_fall(samples));
}

// On carpet the feet resist the turn with their friction alone (a few millimetres of torsional
// friction per contact point, not a glue): the joint moves, slower than on ice, and the pair
// stays coupled.
TEST(Stand, HipYawPitchOnCarpetStaysCoupled) {
  SimRobot robot(builtin_nao_model(), quiet_config());
  JointCommand command = testing::standing_command();
  stand_for(robot, command, 0.5);
  command.position_rad[LHipYawPitch] = -0.3;
  const auto samples = stand_for(robot, command, 1.0);
  for (const auto& s : samples) {
    const auto& q = s.truth.joint_position_rad;
    ASSERT_NEAR(q[RHipYawPitch], q[LHipYawPitch], 0.01) << "t = " << s.frame.time_s;
  }
  EXPECT_FALSE(any_fall(samples));
}

TEST(Stand, JointCommandedBeyondItsLimitStaysWithinIt) {
  SimRobot robot(builtin_nao_model(), quiet_config());
  JointCommand command = testing::standing_command();
  const JointInfo& yaw = joint_info(HeadYaw);
  const JointInfo& roll = joint_info(LShoulderRoll);
  command.position_rad[HeadYaw] = yaw.upper_rad + 1.0;
  command.position_rad[LShoulderRoll] = roll.upper_rad + 1.0;
  const auto samples = stand_for(robot, command, 1.5);
  for (const auto& s : samples) {
    const auto& q = s.truth.joint_position_rad;
    EXPECT_LE(q[HeadYaw], yaw.upper_rad + 0.01) << "t = " << s.frame.time_s;
    EXPECT_LE(q[LShoulderRoll], roll.upper_rad + 0.01) << "t = " << s.frame.time_s;
  }
  // It did go as far as the limit lets it.
  EXPECT_GT(samples.back().truth.joint_position_rad[HeadYaw], yaw.upper_rad - 0.05);
  EXPECT_FALSE(any_fall(samples));
}

class ControlPeriod : public ::testing::TestWithParam<double> {};

TEST_P(ControlPeriod, StandsAndKeepsTime) {
  SimConfig config = quiet_config();
  config.control_dt_s = GetParam();
  SimRobot robot(builtin_nao_model(), config);
  EXPECT_DOUBLE_EQ(robot.cycle_s(), GetParam());
  const auto samples = stand_for(robot, testing::standing_command(), 2.0);
  EXPECT_FALSE(any_fall(samples));
  for (std::size_t k = 1; k < samples.size(); ++k) {
    EXPECT_NEAR(samples[k].frame.time_s - samples[k - 1].frame.time_s, GetParam(), 1e-9);
  }
  // read() advances one cycle after the first: (cycles - 1) cycles of physics steps.
  const long expected_steps =
      static_cast<long>(samples.size() - 1) * std::lround(GetParam() / config.physics_dt_s);
  EXPECT_EQ(robot.physics_steps(), expected_steps);
  EXPECT_NEAR(fsr_total_kg(samples.back().frame), robot.total_mass_kg(),
              0.1 * robot.total_mass_kg());
}

INSTANTIATE_TEST_SUITE_P(DcmAndLola, ControlPeriod, ::testing::Values(0.010, 0.012),
                         [](const auto& info) {
                           return info.param < 0.011 ? std::string("Dcm10ms")
                                                     : std::string("Lola12ms");
                         });

// docs/simulation.md, "Stability at 1, 2 and 5 ms physics steps": at 2 ms the explicit damping
// of HipPitch and KneePitch on the light thigh passes its stability limit, and the robot rocks
// and creeps; the implicit damping holds it still, as 1 ms steps do.
TEST(Stand, ImplicitDampingStandsStillAtTwoMillisecondStepsWhereExplicitCreeps) {
  const auto drift_and_pitch = [](ServoDamping damping) {
    SimConfig config = quiet_config();
    config.physics_dt_s = 0.002;
    config.servo.damping = damping;
    SimRobot robot(builtin_nao_model(), config);
    const auto samples = stand_for(robot, testing::standing_command(), 5.0);
    EXPECT_FALSE(any_fall(samples)) << servo_damping_name(damping);
    EXPECT_NEAR(fsr_total_kg(samples.back().frame), robot.total_mass_kg(),
                0.1 * robot.total_mass_kg())
        << servo_damping_name(damping);
    const Eigen::Vector3d drift =
        samples.back().truth.torso_position_m - samples.front().truth.torso_position_m;
    return std::make_pair(drift.head<2>().norm(), std::abs(samples.back().truth.torso_pitch_rad));
  };
  const auto [implicit_drift_m, implicit_pitch_rad] = drift_and_pitch(ServoDamping::kImplicit);
  EXPECT_LT(implicit_drift_m, 0.005);
  EXPECT_LT(implicit_pitch_rad, 0.05);
  const auto [explicit_drift_m, explicit_pitch_rad] = drift_and_pitch(ServoDamping::kExplicit);
  EXPECT_GT(explicit_drift_m, 0.02) << "if the explicit damping stands still at 2 ms now, "
                                       "docs/simulation.md's stability section is out of date";
  (void)explicit_pitch_rad;
}

TEST(Stand, ZeroStiffnessLetsTheRobotCollapse) {
  SimRobot robot(builtin_nao_model(), quiet_config());
  JointCommand command = testing::standing_command();
  command.stiffness.fill(0.0);
  const auto samples = stand_for(robot, command, 3.0);
  EXPECT_TRUE(any_fall(samples));
}

}  // namespace
}  // namespace gaitcoach
