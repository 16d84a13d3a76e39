// The uncertainty model: seeded per trial, selectable, and each source doing what it says.
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <numeric>
#include <vector>

#include "robot/error.hpp"
#include "robot/model.hpp"
#include "sim/floor.hpp"
#include "sim/friction_patches.hpp"
#include "sim/height_field.hpp"
#include "sim/mass_error.hpp"
#include "sim/push_schedule.hpp"
#include "sim/random_streams.hpp"
#include "sim/servo_error.hpp"
#include "sim/sim_robot.hpp"
#include "sim/uncertainty.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// Stands, swaying the hips a little so that the trajectory is more than a rest pose.
std::vector<GroundTruth> sway(SimRobot& robot, double seconds) {
  std::vector<GroundTruth> out;
  const auto cycles = static_cast<long>(std::lround(seconds / robot.cycle_s()));
  JointCommand c = testing::standing_command();
  for (long k = 0; k < cycles; ++k) {
    robot.read();
    const double roll = 0.04 * std::sin(2.0 * M_PI * 0.8 * k * robot.cycle_s());
    for (Joint j : {LHipRoll, RHipRoll}) c.position_rad[j] = roll;
    for (Joint j : {LAnkleRoll, RAnkleRoll}) c.position_rad[j] = -roll;
    robot.write(c);
    out.push_back(robot.ground_truth());
  }
  return out;
}

SimConfig with(const UncertaintyConfig& u, std::uint64_t seed) {
  SimConfig c;
  c.uncertainty = u;
  c.seed = seed;
  return c;
}

// One source on, the others off.
UncertaintyConfig only(const std::function<void(UncertaintyConfig&)>& set) {
  UncertaintyConfig u = UncertaintyConfig::none();
  set(u);
  return u;
}

double max_torso_gap_m(const std::vector<GroundTruth>& a, const std::vector<GroundTruth>& b) {
  double gap = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    gap = std::max(gap, (a[k].torso_position_m - b[k].torso_position_m).norm());
  }
  return gap;
}

TEST(Uncertainty, NoneGivesTheSameTrajectoryWhateverTheSeed) {
  SimRobot a(builtin_nao_model(), with(UncertaintyConfig::none(), 1));
  SimRobot b(builtin_nao_model(), with(UncertaintyConfig::none(), 2));
  const auto ta = sway(a, 1.0);
  const auto tb = sway(b, 1.0);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  EXPECT_EQ(max_torso_gap_m(ta, tb), 0.0);
  EXPECT_EQ(a.read().accelerometer_mps2, b.read().accelerometer_mps2);
}

TEST(Uncertainty, DefaultGivesEachSeedItsOwnTrajectory) {
  SimRobot a(builtin_nao_model(), with(UncertaintyConfig::defaults(), 1));
  SimRobot b(builtin_nao_model(), with(UncertaintyConfig::defaults(), 2));
  const auto ta = sway(a, 1.0);
  const auto tb = sway(b, 1.0);
  EXPECT_NE(a.state_hash(), b.state_hash());
  EXPECT_GT(max_torso_gap_m(ta, tb), 1e-4);
  EXPECT_NE(a.total_mass_kg(), b.total_mass_kg());
}

TEST(Uncertainty, SameSeedTwiceGivesTheSameState) {
  SimRobot a(builtin_nao_model(), with(UncertaintyConfig::defaults(), 5));
  SimRobot b(builtin_nao_model(), with(UncertaintyConfig::defaults(), 5));
  sway(a, 1.5);
  sway(b, 1.5);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  EXPECT_EQ(a.read().gyroscope_radps, b.read().gyroscope_radps);
}

TEST(Uncertainty, SourcesDrawFromTheirOwnStreams) {
  // Switching pushes off must not change the servo errors a seed gives.
  auto rng = source_stream(9, "servo");
  const ServoError alone = draw_servo_error(ServoErrorConfig{}, 1.0, rng);
  auto again = source_stream(9, "servo");
  source_stream(9, "pushes")();  // another source's stream in between
  const ServoError after = draw_servo_error(ServoErrorConfig{}, 1.0, again);
  EXPECT_EQ(alone.backlash_rad, after.backlash_rad);
  EXPECT_NE(source_stream(9, "servo")(), source_stream(9, "mass")());
  EXPECT_NE(source_stream(9, "servo")(), source_stream(10, "servo")());
}

// --- the loader ---------------------------------------------------------------------------

std::string write_json(const std::string& name, const std::string& text) {
  const auto path = testing::temp_dir("uncertainty") / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string refusal(const std::string& spec) {
  try {
    load_uncertainty(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(UncertaintyFile, PresetsAndSubsets) {
  const UncertaintyConfig none = load_uncertainty("none");
  EXPECT_FALSE(none.servo.enabled || none.sensor_noise.enabled || none.friction_patches.enabled ||
               none.floor.enabled || none.mass.enabled || none.pushes.enabled);
  const UncertaintyConfig d = load_uncertainty("default");
  // The defaults have every source on (docs/uncertainty.md).
  EXPECT_TRUE(d.servo.enabled && d.sensor_noise.enabled && d.friction_patches.enabled &&
              d.floor.enabled && d.mass.enabled && d.pushes.enabled);

  const auto path = write_json("subset.json",
                               R"({"scale": 0.5, "pushes": {"enabled": false},
                                   "floor": {"enabled": false},
                                   "servo": {"enabled": true, "backlash_rad": 0.004}})");
  const UncertaintyConfig u = load_uncertainty(path);
  EXPECT_EQ(u.scale, 0.5);
  EXPECT_FALSE(u.pushes.enabled);
  EXPECT_EQ(u.servo.backlash_rad, 0.004);
  EXPECT_EQ(u.servo.kp_scatter, d.servo.kp_scatter);  // what the file leaves out is the default
  EXPECT_TRUE(u.servo.enabled);
  EXPECT_FALSE(u.floor.enabled);
  EXPECT_TRUE(u.mass.enabled);

  const UncertaintyConfig b =
      load_uncertainty(write_json("base.json", R"({"base": "none", "floor": {"enabled": true}})"));
  EXPECT_TRUE(b.floor.enabled);
  EXPECT_FALSE(b.servo.enabled);

  // Everything written out reads back the same.
  UncertaintyConfig odd = d;
  odd.mass.com_offset_m = 0.0017;
  odd.friction_patches.enabled = false;
  const UncertaintyConfig back = load_uncertainty(write_json("all.json", uncertainty_json(odd)));
  EXPECT_EQ(back.mass.com_offset_m, 0.0017);
  EXPECT_FALSE(back.friction_patches.enabled);
  EXPECT_EQ(uncertainty_json(back), uncertainty_json(odd));
}

TEST(UncertaintyFile, BadFilesAreRefusedNamingFileAndKey) {
  const auto unknown = write_json("unknown.json", R"({"servo": {"backlash": 0.01}})");
  EXPECT_EQ(refusal(unknown), unknown + ": unknown key \"servo.backlash\"");
  const auto section = write_json("section.json", R"({"wind": {}})");
  EXPECT_EQ(refusal(section), section + ": unknown key \"wind\"");
  const auto type = write_json("type.json", R"({"pushes": {"force_n": "strong"}})");
  EXPECT_EQ(refusal(type), type + ": 'pushes.force_n' must be a number, not string");
  const auto flag = write_json("flag.json", R"({"floor": {"enabled": 1}})");
  EXPECT_EQ(refusal(flag), flag + ": 'floor.enabled' must be true or false, not number");
  const auto range = write_json("range.json", R"({"servo": {"backlash_rad": 0.5}})");
  EXPECT_EQ(refusal(range), range + ": 'servo.backlash_rad' = 0.5 is out of range [0, 0.05]");
  const auto negative = write_json("negative.json", R"({"scale": -1})");
  EXPECT_NE(refusal(negative).find("'scale' = -1 is out of range"), std::string::npos);
  const auto scaled = write_json("scaled.json", R"({"scale": 5, "mass": {"mass_fraction": 0.3}})");
  EXPECT_NE(refusal(scaled).find("mass.mass_fraction"), std::string::npos);
  const auto broken = write_json("broken.json", R"({"scale": )");
  EXPECT_NE(refusal(broken).find(broken + ": not valid JSON"), std::string::npos);
  EXPECT_NE(refusal("/nonexistent/u.json").find("cannot read '/nonexistent/u.json'"),
            std::string::npos);
}

TEST(UncertaintyFile, SimulationRefusesAConfigOutOfRange) {
  SimConfig c;
  c.uncertainty.servo.kp_scatter = 2.0;
  EXPECT_THROW(SimRobot(builtin_nao_model(), c), InputError);
}

// --- the uneven floor ---------------------------------------------------------------------

TEST(UnevenFloor, HeightsHaveTheAmplitudeAndCorrelationLength) {
  const UncertaintyConfig u = UncertaintyConfig::defaults();
  auto rng = source_stream(3, "uneven_floor");
  const HeightField h = HeightField::generate(u.floor, u.area, u.floor.amplitude_m, rng);
  EXPECT_LE(h.x0_m(), u.area.x_min_m);
  EXPECT_GE(h.x_max_m(), u.area.x_max_m);
  EXPECT_GE(h.y_max_m(), u.area.half_width_m);
  const auto& z = h.heights_m();
  double peak = 0.0, sum = 0.0, sum2 = 0.0;
  for (double v : z) {
    peak = std::max(peak, std::abs(v));
    sum += v;
    sum2 += v * v;
  }
  const double n = static_cast<double>(z.size());
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(peak, u.floor.amplitude_m, 1e-12);
  EXPECT_GT(sd, u.floor.amplitude_m / 6);  // a field of bumps, not one spike
  EXPECT_LT(std::abs(mean), sd / 2);

  // Correlation at a given lag along x.
  auto correlation = [&](int lag) {
    double s = 0.0;
    long count = 0;
    for (int r = 0; r < h.rows(); ++r) {
      for (int c = 0; c + lag < h.columns(); ++c) {
        s += (h.at(c, r) - mean) * (h.at(c + lag, r) - mean);
        ++count;
      }
    }
    return s / static_cast<double>(count) / (sd * sd);
  };
  const int per_length =
      static_cast<int>(std::lround(u.floor.correlation_length_m / h.spacing_m()));
  EXPECT_GT(correlation(1), 0.8);
  EXPECT_NEAR(correlation(per_length), std::exp(-1.0), 0.12);
  EXPECT_LT(std::abs(correlation(5 * per_length)), 0.1);
}

TEST(UnevenFloor, BulletsHeightfieldIsWhereTheHeightsSayItIs) {
  const UncertaintyConfig u = only([](UncertaintyConfig& c) { c.floor.enabled = true; });
  Floor floor(FloorConfig{}, SoleConfig{}, u, 4);
  ASSERT_NE(floor.height_field(), nullptr);
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btCollisionWorld world(&dispatcher, &broadphase, &config);
  floor.add_to(world);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(u.area.x_min_m, u.area.x_max_m);
  std::uniform_real_distribution<double> y(-u.area.half_width_m, u.area.half_width_m);
  for (int k = 0; k < 50; ++k) {
    const btVector3 from(x(rng), y(rng), 0.1);
    const btVector3 to(from.x(), from.y(), -0.1);
    btCollisionWorld::ClosestRayResultCallback hit(from, to);
    world.rayTest(from, to, hit);
    ASSERT_TRUE(hit.hasHit());
    // Bullet's triangles against our bilinear heights: equal to well under 0.1 mm.
    EXPECT_NEAR(hit.m_hitPointWorld.z(), floor.height_m(from.x(), from.y()), 1e-4)
        << "at " << from.x() << ", " << from.y();
  }
  floor.remove_from(world);
}

TEST(UnevenFloor, RobotStandsFiveSecondsOnIt) {
  const UncertaintyConfig u = only([](UncertaintyConfig& c) { c.floor.enabled = true; });
  const SimConfig config = with(u, 6);
  SimRobot robot(builtin_nao_model(), config);
  JointCommand command = testing::standing_command();
  bool fell = false;
  for (int k = 0; k < 250; ++k) {
    robot.read();
    robot.write(command);
    fell = fell || robot.ground_truth().fallen;
  }
  EXPECT_FALSE(fell);
  const GroundTruth g = robot.ground_truth();
  EXPECT_TRUE(g.left_contact && g.right_contact);
  EXPECT_LT(std::abs(g.torso_roll_rad), 0.05);
  EXPECT_LT(std::abs(g.torso_pitch_rad), 0.1);
  // The soles rest on this floor, not on the plane: within a millimetre of its highest point
  // under each sole (the same seed gives the same floor).
  const Floor floor(config.floor, config.sole, u, config.seed);
  for (const Eigen::Vector3d& sole : {g.left_sole_m, g.right_sole_m}) {
    const double top =
        floor.highest_m(sole.x() - 0.05, sole.x() + 0.11, sole.y() - 0.045, sole.y() + 0.045);
    EXPECT_NEAR(sole.z(), top, 1.5e-3) << "sole at " << sole.transpose();
  }
}

// --- patch friction -----------------------------------------------------------------------

TEST(PatchFriction, FactorsLieInTheirRangeAndCoverIt) {
  const UncertaintyConfig u = UncertaintyConfig::defaults();
  auto rng = source_stream(8, "friction_patches");
  const double v = u.friction_patches.variation;
  const FrictionPatches p = FrictionPatches::generate(u.friction_patches, u.area, v, rng);
  EXPECT_EQ(p.columns(), static_cast<int>(std::ceil((u.area.x_max_m - u.area.x_min_m) / 0.5)));
  const auto [lo, hi] = std::minmax_element(p.factors().begin(), p.factors().end());
  EXPECT_GE(*lo, 1.0 - v);
  EXPECT_LE(*hi, 1.0 + v);
  EXPECT_LT(*lo, 1.0 - v / 2);  // drawn across the range, not bunched
  EXPECT_GT(*hi, 1.0 + v / 2);
  // One patch, one value; beyond the area the nominal carpet.
  EXPECT_EQ(p.factor_at(0.01, 0.01), p.factor_at(0.49, 0.49));
  EXPECT_EQ(p.factor_at(50.0, 0.0), 1.0);
}

// Twists the feet against the carpet (one HipYawPitch motor turns them against each other):
// on a slippery carpet they turn, so the friction coefficient shows in the trajectory.
std::uint64_t twist(const SimConfig& config) {
  SimRobot robot(builtin_nao_model(), config);
  JointCommand command = testing::standing_command();
  for (int k = 0; k < 40; ++k) {
    robot.read();
    command.position_rad[LHipYawPitch] = -0.3 * std::min(1.0, k / 20.0);
    robot.write(command);
  }
  return robot.state_hash();
}

TEST(PatchFriction, ContactsOnAPatchGetItsFriction) {
  // One 1 m patch around the robot, so that every contact lies in it.
  UncertaintyConfig u = only([](UncertaintyConfig& c) { c.friction_patches.enabled = true; });
  u.area = {-0.5, 0.5, 0.5};
  u.friction_patches.patch_m = 1.0;
  u.friction_patches.variation = 0.5;
  SimConfig patched = with(u, 2);
  patched.floor.friction = 0.1;
  // Bullet's spinning friction mixes both bodies' sliding and spinning coefficients; with the
  // carpet's at 0 it is the sliding one, so that both worlds round alike.
  patched.floor.spinning_friction = 0.0;
  const Floor floor(patched.floor, patched.sole, u, patched.seed);
  const double f = floor.friction_factor(0.0, 0.0);
  ASSERT_GT(std::abs(f - 1.0), 0.05) << "pick a seed whose patch differs from the carpet";

  // The same as a plain carpet with the patch's friction, and not as the nominal carpet.
  SimConfig equivalent = with(UncertaintyConfig::none(), 2);
  equivalent.floor.friction = patched.floor.friction * f;
  equivalent.floor.spinning_friction = 0.0;
  SimConfig nominal = with(UncertaintyConfig::none(), 2);
  nominal.floor.friction = patched.floor.friction;
  nominal.floor.spinning_friction = 0.0;
  EXPECT_EQ(twist(patched), twist(equivalent));
  EXPECT_NE(twist(patched), twist(nominal));
}

// --- pushes --------------------------------------------------------------------------------

TEST(Pushes, ScheduleIsHorizontalWithinItsForceRange) {
  PushConfig config;
  config.mean_interval_s = 1.0;
  PushSchedule schedule(config, 1.0, source_stream(1, "pushes"));
  double pushed_s = 0.0;
  const double dt_s = 0.001;
  for (double t = 0; t < 100.0; t += dt_s) {
    const Eigen::Vector3d f = schedule.force_at(t);
    if (f.squaredNorm() == 0) continue;
    pushed_s += dt_s;
    EXPECT_EQ(f.z(), 0.0);
    EXPECT_GE(f.norm(), 0.5 * config.force_n - 1e-12);
    EXPECT_LE(f.norm(), config.force_n + 1e-12);
  }
  // About 100 s / (1 s gap + 0.1 s push) pushes of 0.1 s each.
  EXPECT_GT(schedule.pushes_started(), 60);
  EXPECT_LT(schedule.pushes_started(), 130);
  EXPECT_NEAR(pushed_s, 0.1 * schedule.pushes_started(), 0.02 * schedule.pushes_started());
}

TEST(Pushes, APushMovesTheTorso) {
  UncertaintyConfig u = only([](UncertaintyConfig& c) { c.pushes.enabled = true; });
  u.pushes.mean_interval_s = 0.2;
  u.pushes.force_n = 15.0;
  SimRobot pushed(builtin_nao_model(), with(u, 3));
  SimRobot still(builtin_nao_model(), with(UncertaintyConfig::none(), 3));
  JointCommand command = testing::standing_command();
  double gap_m = 0.0;
  for (int k = 0; k < 75; ++k) {
    pushed.read();
    still.read();
    pushed.write(command);
    still.write(command);
    const Eigen::Vector3d d =
        pushed.ground_truth().torso_position_m - still.ground_truth().torso_position_m;
    gap_m = std::max(gap_m, d.head<2>().norm());
  }
  EXPECT_GT(gap_m, 0.003);
}

// --- servo error ---------------------------------------------------------------------------

TEST(ServoError, EncodersDisagreeWithTheTrueJointsByTheCalibrationError) {
  UncertaintyConfig u = only([](UncertaintyConfig& c) { c.servo.enabled = true; });
  u.servo.offset_sigma_rad = 0.01;
  const SimConfig config = with(u, 4);
  SimRobot robot(builtin_nao_model(), config);
  JointCommand command = testing::standing_command();
  SensorFrame frame;
  for (int k = 0; k < 25; ++k) {
    frame = robot.read();
    robot.write(command);
  }
  const GroundTruth g = robot.ground_truth();
  auto rng = source_stream(config.seed, "servo");
  const ServoError drawn = draw_servo_error(u.servo, 1.0, rng);
  for (const auto& info : joint_table()) {
    if (info.joint == LHand || info.joint == RHand) continue;
    EXPECT_NEAR(frame.joint_position_rad[info.joint] - g.joint_position_rad[info.joint],
                drawn.encoder_offset_rad[info.joint], 1e-12)
        << info.name;
  }
  // The servo closes its loop on its encoder: an unloaded joint reads the command while it
  // really stands off by the calibration error.
  ASSERT_GT(std::abs(drawn.encoder_offset_rad[HeadYaw]), 0.004);
  EXPECT_NEAR(frame.joint_position_rad[HeadYaw], command.position_rad[HeadYaw],
              drawn.backlash_rad[HeadYaw] + 1e-3);
  EXPECT_NEAR(g.joint_position_rad[HeadYaw],
              command.position_rad[HeadYaw] - drawn.encoder_offset_rad[HeadYaw],
              drawn.backlash_rad[HeadYaw] + 1e-3);
}

UncertaintyConfig play_only(double backlash_rad) {
  UncertaintyConfig play = only([](UncertaintyConfig& c) { c.servo.enabled = true; });
  play.servo.offset_sigma_rad = 0.0;
  play.servo.kp_scatter = 0.0;
  play.servo.backlash_rad = backlash_rad;
  return play;
}

// The encoders sit on the joints' axes, past the gears: a servo holding a load finds its joint
// through the play, so the play does not move where a loaded joint stands.
TEST(ServoError, GearPlayDoesNotMoveWhereALoadedJointStands) {
  const UncertaintyConfig play = play_only(0.02);
  SimRobot loose(builtin_nao_model(), with(play, 1));
  SimRobot tight(builtin_nao_model(), with(UncertaintyConfig::none(), 1));
  JointCommand command = testing::standing_command();
  for (int k = 0; k < 100; ++k) {
    loose.read();
    tight.read();
    loose.write(command);
    tight.write(command);
  }
  ASSERT_FALSE(loose.ground_truth().fallen);
  for (Joint j : {LKneePitch, RKneePitch, LAnklePitch, RAnklePitch, LHipPitch, RHipPitch}) {
    // A dead band on the servo's error would leave each joint up to 10 to 20 mrad off.
    EXPECT_NEAR(loose.ground_truth().joint_position_rad[j],
                tight.ground_truth().joint_position_rad[j], 0.002)
        << joint_info(j).name;
  }
}

// What the play does cost: each reversal, the motor crosses the gap before it drives the joint
// again, so a joint moved back and forth lags further behind its commands.
TEST(ServoError, GearPlayDelaysAJointEachTimeItReverses) {
  auto tracking_error = [](const UncertaintyConfig& u) {
    SimRobot robot(builtin_nao_model(), with(u, 1));
    JointCommand command = testing::standing_command();
    double error = 0.0;
    for (int k = 0; k < 100; ++k) {
      command.position_rad[HeadYaw] = (k / 10) % 2 == 0 ? 0.2 : -0.2;
      robot.read();
      robot.write(command);
      error += std::abs(robot.ground_truth().joint_position_rad[HeadYaw] -
                        command.position_rad[HeadYaw]);
    }
    return error;
  };
  EXPECT_GT(tracking_error(play_only(0.03)), tracking_error(UncertaintyConfig::none()) * 1.05);
}

// --- mass error ----------------------------------------------------------------------------

TEST(MassError, LinksAreOffWithinTheirRange) {
  const RobotModel model = builtin_nao_model();
  const MassErrorConfig config;
  auto rng = source_stream(2, "mass");
  const RobotModel off = perturb_masses(model, config, 1.0, rng);
  ASSERT_EQ(off.links.size(), model.links.size());
  int changed = 0;
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    const Link& a = model.links[i];
    const Link& b = off.links[i];
    if (a.mass_kg <= 0) continue;
    EXPECT_LE(std::abs(b.mass_kg / a.mass_kg - 1.0), config.mass_fraction + 1e-12) << a.name;
    EXPECT_LE((b.com_m - a.com_m).cwiseAbs().maxCoeff(), config.com_offset_m + 1e-12) << a.name;
    if (b.mass_kg != a.mass_kg) ++changed;
  }
  EXPECT_GT(changed, 10);
  auto rng0 = source_stream(2, "mass");
  const RobotModel same = perturb_masses(model, config, 0.0, rng0);
  EXPECT_EQ(same.total_mass_kg(), model.total_mass_kg());
}

}  // namespace
}  // namespace gaitcoach
