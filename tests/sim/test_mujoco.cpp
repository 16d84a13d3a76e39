// The MuJoCo Nao (--physics mujoco): the same robot as the Bullet one, on another engine.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "robot/joints.hpp"
#include "robot/model.hpp"
#include "sim/floor.hpp"
#include "sim/mujoco_robot.hpp"
#include "sim/servo_law.hpp"
#include "sim/sim_robot.hpp"
#include "sim/uncertainty.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

SimConfig mujoco_config() {
  SimConfig c;
  c.physics = Physics::kMujoco;
  c.noise.enabled = false;
  return c;
}

std::vector<GroundTruth> hold(SimulatedRobot& robot, const JointCommand& command, double seconds,
                              std::vector<SensorFrame>* frames = nullptr) {
  std::vector<GroundTruth> out;
  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  for (long k = 0; k < cycles; ++k) {
    const SensorFrame f = robot.read();
    robot.write(command);
    if (frames) frames->push_back(f);
    out.push_back(robot.ground_truth());
  }
  return out;
}

TEST(Mujoco, TheFactoryMakesTheEngineTheConfigNames) {
  const auto robot = make_sim_robot(builtin_nao_model(), mujoco_config());
  EXPECT_NE(dynamic_cast<MujocoRobot*>(robot.get()), nullptr);
  SimConfig bullet = mujoco_config();
  bullet.physics = Physics::kBullet;
  EXPECT_NE(dynamic_cast<SimRobot*>(make_sim_robot(builtin_nao_model(), bullet).get()), nullptr);
}

TEST(Mujoco, AStandingNaoLoadsAllEightFsrsWithItsMass) {
  MujocoRobot robot(builtin_nao_model(), mujoco_config());
  EXPECT_NEAR(robot.total_mass_kg(), builtin_nao_model().total_mass_kg(), 1e-9);
  std::vector<SensorFrame> frames;
  const auto truth = hold(robot, testing::standing_command(), 3.0, &frames);
  for (const auto& t : truth) ASSERT_FALSE(t.fallen) << "t = " << t.time_s;
  const double mass_kg = robot.total_mass_kg();
  for (std::size_t k = frames.size() / 2; k < frames.size(); ++k) {
    const SensorFrame& f = frames[k];
    const double total = std::accumulate(f.fsr_kg.begin(), f.fsr_kg.end(), 0.0);
    EXPECT_NEAR(total, mass_kg, 0.03 * mass_kg) << "t = " << f.time_s;
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      EXPECT_GT(f.fsr_kg[i], 0.1) << "FSR " << i << " at t = " << f.time_s;
    }
    EXPECT_NEAR(f.accelerometer_mps2[2], 9.81, 0.1) << "t = " << f.time_s;
  }
  const auto contacts = robot.foot_contacts();
  EXPECT_EQ(contacts[0].points, 4);
  EXPECT_EQ(contacts[1].points, 4);
  // Bent knees: the torso below its straight-leg height, well above the fall threshold.
  EXPECT_GT(truth.back().torso_position_m.z(), 0.25);
  EXPECT_LT(truth.back().torso_position_m.z(), 0.34);
}

TEST(Mujoco, RHipYawPitchFollowsLHipYawPitch) {
  MujocoRobot robot(builtin_nao_model(), mujoco_config());
  JointCommand command = testing::standing_command();
  hold(robot, command, 0.5);
  command.position_rad[LHipYawPitch] = -0.3;
  command.position_rad[RHipYawPitch] = 0.4;  // ignored: one motor drives both
  const auto truth = hold(robot, command, 1.5);
  for (const auto& t : truth) {
    ASSERT_NEAR(t.joint_position_rad[RHipYawPitch], t.joint_position_rad[LHipYawPitch], 0.01)
        << "t = " << t.time_s;
    ASSERT_FALSE(t.fallen) << "t = " << t.time_s;
  }
  // It moved: the coupling is not a lock.
  EXPECT_LT(truth.back().joint_position_rad[LHipYawPitch], -0.15);
}

// One physics step per control cycle and no latency: the second read() runs exactly one step
// with the written command, from the same rest posture in both engines (same joint angles, no
// speed). The torques must agree to the last bit: one servo law, one set of parameters.
TEST(ServoLaw, SameErrorAndSpeedGiveTheSameTorqueInBothEngines) {
  SimConfig config = mujoco_config();
  config.control_dt_s = config.physics_dt_s;
  config.servo.latency_cycles = 0;
  const std::vector<std::pair<Joint, double>> errors = {
      {LKneePitch, 0.02},    {RHipRoll, -0.01}, {LAnklePitch, 0.3},  // the last one saturates
      {LShoulderPitch, 0.1}, {HeadYaw, -0.05},  {LHipYawPitch, 0.04}};
  for (const auto& [joint, error] : errors) {
    std::array<double, 2> torque{};
    for (Physics physics : {Physics::kBullet, Physics::kMujoco}) {
      config.physics = physics;
      const auto robot = make_sim_robot(builtin_nao_model(), config);
      JointCommand command = testing::standing_command();
      robot->read();
      command.position_rad[joint] += error;
      robot->write(command);
      robot->read();
      torque[physics == Physics::kMujoco] = robot->servo_torque_nm(joint);
    }
    EXPECT_NE(torque[0], 0.0) << joint_table()[joint].name;
    EXPECT_EQ(torque[0], torque[1]) << joint_table()[joint].name;
  }
}

// The torque-speed line and the stiffness scale: the law is one function of error and speed.
TEST(ServoLaw, TorqueFallsWithSpeedAlongTheMotorsLine) {
  const ServoParams p = servo_params(LKneePitch, ServoConfig{}, 0.05, 0.01, 1.0, 1.5e-3);
  DriveState drive;
  const double stall = servo_torque(p, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, drive, 0.001, true);
  EXPECT_NEAR(stall, p.stall_torque_nm, 1e-12);
  const double half_speed = 0.5 * p.no_load_speed_radps;
  const double moving = servo_torque(p, 1.0, 1.0, 0.0, half_speed, 0.0, 0.0, drive, 0.001, true);
  EXPECT_NEAR(moving, 0.5 * p.stall_torque_nm - p.friction_nm_per_radps * half_speed, 1e-12);
  const double soft = servo_torque(p, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, drive, 0.001, true);
  EXPECT_NEAR(soft, 0.5 * p.stall_torque_nm, 1e-12);
}

// The implicit damping is the explicit law for a short step and never more than the joint's
// own link over the step, however long (a light link between two servos stays stable).
TEST(ServoLaw, ImplicitDampingIsExplicitForShortStepsAndBoundedForLongOnes) {
  ServoConfig implicit;
  implicit.damping = ServoDamping::kImplicit;
  const double link = 0.003;
  const ServoParams e = servo_params(LHipPitch, ServoConfig{}, 0.05, link, 1.0, 1.5e-3);
  const ServoParams i = servo_params(LHipPitch, implicit, 0.05, link, 1.0, 1.5e-3);
  EXPECT_EQ(e.damping_inertia_kgm2, 0.0);
  EXPECT_EQ(i.damping_inertia_kgm2, link);
  const double speed = 0.2;  // slow enough to stay under the torque cap
  const auto damping_nm = [&](const ServoParams& p, double dt) {
    DriveState drive;
    return servo_torque(p, 0.0, 1.0, 0.0, speed, 0.0, 0.0, drive, dt, true) +
           p.friction_nm_per_radps * speed;
  };
  EXPECT_NEAR(damping_nm(i, 1e-9), damping_nm(e, 1e-9), 1e-5 * std::abs(damping_nm(e, 1e-9)));
  EXPECT_NEAR(damping_nm(e, 0.005), -e.kd * speed, 1e-12);
  for (double dt : {0.001, 0.002, 0.005, 0.01}) {
    EXPECT_LT(std::abs(damping_nm(i, dt)), std::abs(damping_nm(e, dt))) << dt;
    EXPECT_LT(std::abs(damping_nm(i, dt)), link / dt * speed) << dt;
  }
}

// The default world (noise, patches, mass, pushes) on MuJoCo: a trial's result does not depend
// on how many trials run beside it.
TEST(Mujoco, TrialsAreIdenticalOnOneAndTwoThreads) {
  SimConfig config = mujoco_config();
  config.noise.enabled = true;
  config.uncertainty = UncertaintyConfig::defaults();
  auto run = [&](std::uint64_t seed) {
    SimConfig c = config;
    c.seed = seed;
    MujocoRobot robot(builtin_nao_model(), c);
    hold(robot, testing::standing_command(), 2.0);
    return robot.state_hash();
  };
  const std::uint64_t a1 = run(1), b1 = run(2);
  std::uint64_t a2 = 0, b2 = 0;
  std::thread ta([&] { a2 = run(1); });
  std::thread tb([&] { b2 = run(2); });
  ta.join();
  tb.join();
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(b1, b2);
  EXPECT_NE(a1, b1);
}

// MuJoCo's heightfield holds the same heights as Bullet's, where the HeightField says they are.
TEST(Mujoco, TheUnevenFloorIsWhereTheHeightsSayItIs) {
  SimConfig config = mujoco_config();
  config.uncertainty = UncertaintyConfig::none();
  config.uncertainty.floor.enabled = true;
  config.uncertainty.floor.amplitude_m = 0.01;
  config.seed = 4;
  MujocoRobot robot(builtin_nao_model(), config);
  const Floor floor(config.floor, config.sole, config.uncertainty, config.seed);
  const HeightField& h = *floor.height_field();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(h.x0_m(), h.x_max_m());
  std::uniform_real_distribution<double> y(h.y0_m(), h.y_max_m());
  for (int k = 0; k < 50; ++k) {
    const double px = x(rng), py = y(rng);
    // MuJoCo's triangles against the bilinear heights: within 2 % of the 10 mm amplitude (a
    // grid transposed or flipped would be off by millimetres).
    EXPECT_NEAR(robot.floor_height_m(px, py), floor.height_m(px, py), 2e-4)
        << "at " << px << ", " << py;
  }
  // Outside the field: the flat floor 1 cm below its lowest point.
  EXPECT_NEAR(robot.floor_height_m(h.x_max_m() + 1.0, 0.0), h.min_m() - 0.01, 1e-9);
}

TEST(Mujoco, StandsOnTheUnevenFloorWithItsSolesOnIt) {
  SimConfig config = mujoco_config();
  config.uncertainty = UncertaintyConfig::none();
  config.uncertainty.floor.enabled = true;
  config.uncertainty.floor.amplitude_m = 0.005;
  MujocoRobot robot(builtin_nao_model(), config);
  const auto truth = hold(robot, testing::standing_command(), 2.0);
  for (const auto& t : truth) ASSERT_FALSE(t.fallen) << "t = " << t.time_s;
  Floor floor(config.floor, config.sole, config.uncertainty, config.seed);
  for (const auto& sole : robot.sole_poses_world()) {
    const Eigen::Vector3d p = sole.translation();
    // The sole plane rests on the pads' lowest points, within the carpet's give and the
    // field's slope under a 16 cm foot.
    EXPECT_NEAR(p.z(), floor.height_m(p.x(), p.y()), 0.004) << p.transpose();
  }
}

}  // namespace
}  // namespace gaitcoach
