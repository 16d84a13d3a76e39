// How the simulated soles stand on the carpet: the whole sole carries the robot, every FSR
// feels its share, and the carpet is the same carpet however many points a sole stands on.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "robot/joints.hpp"
#include "robot/model.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

SimConfig still_world(SoleContact contact) {
  SimConfig c;
  c.uncertainty = UncertaintyConfig::none();
  c.noise.enabled = false;
  c.sole.contact = contact;
  return c;
}

struct Stood {
  std::array<double, kFsrCount> fsr_kg{};
  Eigen::Vector2d cop_fsr_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();
  std::array<int, 2> fewest_points{1 << 30, 1 << 30};
  double torso_height_m = 0.0;
  bool fallen = false;
};

// Holds `command` for `seconds`; FSRs, pressure and mass are averaged over the last second.
Stood stand(SimRobot& robot, const JointCommand& command, double seconds) {
  Stood out;
  const long cycles = std::lround(seconds / robot.cycle_s());
  const long from = cycles - std::lround(1.0 / robot.cycle_s());
  long n = 0;
  for (long k = 0; k < cycles; ++k) {
    const SensorFrame frame = robot.read();
    robot.write(command);
    out.fallen = out.fallen || robot.ground_truth().fallen;
    if (k < from) continue;
    const auto at = robot.fsr_world_m();
    double load = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      out.fsr_kg[i] += frame.fsr_kg[i];
      load += frame.fsr_kg[i];
      moment += frame.fsr_kg[i] * at[i].head<2>();
    }
    out.cop_fsr_m += moment / load;
    out.com_m += robot.com_world_m().head<2>();
    const auto contacts = robot.foot_contacts();
    for (std::size_t f = 0; f < 2; ++f) {
      out.fewest_points[f] = std::min(out.fewest_points[f], contacts[f].points);
    }
    ++n;
  }
  for (auto& v : out.fsr_kg) v /= static_cast<double>(n);
  out.cop_fsr_m /= static_cast<double>(n);
  out.com_m /= static_cast<double>(n);
  out.torso_height_m = robot.ground_truth().torso_position_m.z();
  return out;
}

JointCommand standing() {
  JointCommand c;
  c.position_rad = SimRobot::standing_posture();
  c.stiffness.fill(1.0);
  return c;
}

TEST(Soles, AStandingFootLoadsAllFourFsrsAndPressesUnderTheCentreOfMass) {
  const RobotModel model = builtin_nao_model();
  SimRobot robot(model, still_world(SoleContact::kPads));
  const Stood s = stand(robot, standing(), 10.0);
  ASSERT_FALSE(s.fallen);
  for (std::size_t f = 0; f < 2; ++f) {
    double foot = 0.0;
    for (std::size_t k = 0; k < 4; ++k) foot += s.fsr_kg[4 * f + k];
    ASSERT_GT(foot, 0.0);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_GE(s.fsr_kg[4 * f + k] / foot, 0.10) << "FSR " << 4 * f + k;
    }
  }
  // Statics: the floor pushes up under the centre of mass.
  EXPECT_LT((s.cop_fsr_m - s.com_m).norm(), 0.005);
  EXPECT_GE(s.fewest_points[0], 4);
  EXPECT_GE(s.fewest_points[1], 4);
}

// A servo that holds the foot a milliradian off the leg's pose must not tip it onto two
// corners: the carpet's give takes the tilt under every point, whichever way the sole touches.
TEST(Soles, AFootTiltedOneMilliradianStillHasFourContacts) {
  const RobotModel model = builtin_nao_model();
  for (const SoleContact sole : {SoleContact::kPads, SoleContact::kMultipoint,
                                 SoleContact::kBoxFloor, SoleContact::kCorners}) {
    for (const Joint tilt : {LAnkleRoll, LAnklePitch}) {
      for (const double by : {0.001, -0.001}) {
        SimRobot robot(model, still_world(sole));
        JointCommand c = standing();
        c.position_rad[tilt] += by;
        const Stood s = stand(robot, c, 3.0);
        ASSERT_FALSE(s.fallen);
        EXPECT_GE(s.fewest_points[0], 4)
            << sole_contact_name(sole) << " " << joint_info(tilt).name << " " << by;
        EXPECT_GE(s.fewest_points[1], 4)
            << sole_contact_name(sole) << " " << joint_info(tilt).name << " " << by;
      }
    }
  }
}

// The carpet is stated per area of sole: more points under a sole share it, so a standing robot
// sinks as far on 4 pads as on 9 or 16.
TEST(Soles, StandingSinkageDoesNotChangeWithTheNumberOfContactPoints) {
  const RobotModel model = builtin_nao_model();
  auto height = [&](int rows, int columns) {
    SimConfig c = still_world(SoleContact::kPads);
    c.sole.pad_rows = rows;
    c.sole.pad_columns = columns;
    SimRobot robot(model, c);
    return stand(robot, standing(), 3.0).torso_height_m;
  };
  SimConfig c = still_world(SoleContact::kPads);
  const double weight_n = 9.81 * SimRobot(model, c).total_mass_kg();
  const double sinkage_m = 0.5 * weight_n / (c.floor.stiffness_npm_per_m2 * c.floor.sole_area_m2);
  const double h4 = height(2, 2);
  // A tenth of the sinkage: per-point stiffness would sink 9 pads 2.25 times less than 4.
  EXPECT_NEAR(height(3, 3), h4, 0.1 * sinkage_m);
  EXPECT_NEAR(height(4, 4), h4, 0.1 * sinkage_m);
}

}  // namespace
}  // namespace gaitcoach
