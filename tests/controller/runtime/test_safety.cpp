#include "controller/runtime/safety.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <limits>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A mid_range_posture posture well inside every joint's limits.
JointArray<double> mid_range_posture() {
  JointArray<double> q{};
  for (const JointInfo& info : joint_table())
    q[info.joint] = 0.5 * (info.lower_rad + info.upper_rad);
  q[LHipPitch] = q[RHipPitch] = -0.3;
  q[LKneePitch] = q[RKneePitch] = 0.6;
  q[LAnklePitch] = q[RAnklePitch] = -0.3;
  q[RHipYawPitch] = q[LHipYawPitch];
  return q;
}

// Stands in for the simulation or the LoLA client: hands out `next` with a clock that advances
// one cycle per read (unless the test sets times itself) and keeps every command written.
class SafetyRobot : public RobotInterface {
 public:
  explicit SafetyRobot(double cycle_s = 0.02) : cycle_s_(cycle_s) {
    next.joint_position_rad = mid_range_posture();
  }
  SensorFrame read() override {
    SensorFrame frame = next;
    if (auto_clock) frame.time_s = reads * cycle_s_;
    ++reads;
    return frame;
  }
  void write(const JointCommand& command) override { written.push_back(command); }
  double cycle_s() const override { return cycle_s_; }

  SensorFrame next;
  bool auto_clock = true;
  int reads = 0;
  std::vector<JointCommand> written;

 private:
  double cycle_s_;
};

JointCommand command_at(const JointArray<double>& position_rad, double stiffness = 1.0) {
  JointCommand c;
  c.position_rad = position_rad;
  c.stiffness.fill(stiffness);
  return c;
}

const JointCommand& cycle(SafeRobot& safe, SafetyRobot& robot, const JointCommand& command) {
  safe.read();
  safe.write(command);
  return robot.written.back();
}

void run_until_active(SafeRobot& safe, SafetyRobot& robot) {
  const JointCommand stand = command_at(mid_range_posture());
  for (int i = 0; i < 1000 && safe.state() != SafetyState::kActive; ++i) cycle(safe, robot, stand);
  ASSERT_EQ(safe.state(), SafetyState::kActive);
}

bool all_finite(const JointCommand& c) {
  for (int j = 0; j < kJointCount; ++j) {
    if (!std::isfinite(c.position_rad[j]) || !std::isfinite(c.stiffness[j])) return false;
  }
  return true;
}

TEST(SafeRobot, NeverForwardsAPositionOutsideTheJointLimits) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  JointArray<double> beyond_upper{}, beyond_lower{};
  for (const JointInfo& info : joint_table()) {
    beyond_upper[info.joint] = info.upper_rad + 1.0;
    beyond_lower[info.joint] = info.lower_rad - 1.0;
  }
  for (bool upper : {true, false}) {
    const JointArray<double>& target = upper ? beyond_upper : beyond_lower;
    for (int i = 0; i < 100; ++i) {
      const JointCommand& out = cycle(safe, robot, command_at(target));
      for (const JointInfo& info : joint_table()) {
        EXPECT_GE(out.position_rad[info.joint], info.lower_rad) << info.name;
        EXPECT_LE(out.position_rad[info.joint], info.upper_rad) << info.name;
      }
    }
    // After enough cycles every joint sits on the limit it was pushed against.
    const JointCommand& out = robot.written.back();
    for (const JointInfo& info : joint_table()) {
      EXPECT_EQ(out.position_rad[info.joint], upper ? info.upper_rad : info.lower_rad) << info.name;
    }
  }
}

TEST(SafeRobot, LimitsEachCycleChangeToVelocityTimesCycle) {
  for (double cycle_s : {0.02, 0.012}) {
    SafetyRobot robot(cycle_s);
    SafeRobot safe(robot);
    JointArray<double> far{};
    for (const JointInfo& info : joint_table()) far[info.joint] = info.upper_rad;
    far[RHipYawPitch] = far[LHipYawPitch];

    JointArray<double> previous = mid_range_posture();
    bool moving = true;
    for (int i = 0; i < 200 && moving; ++i) {
      const JointCommand out = cycle(safe, robot, command_at(far));
      moving = false;
      for (const JointInfo& info : joint_table()) {
        const double step_rad = info.urdf_velocity_radps * cycle_s;
        const double change_rad = out.position_rad[info.joint] - previous[info.joint];
        EXPECT_LE(std::abs(change_rad), step_rad * (1 + 1e-12)) << info.name;
        // The first cycle is a full step for every joint (all start more than a step away).
        if (i == 0) {
          EXPECT_NEAR(change_rad, step_rad, 1e-12) << info.name << " dt " << cycle_s;
        }
        if (out.position_rad[info.joint] != far[info.joint]) moving = true;
      }
      previous = out.position_rad;
    }
    EXPECT_FALSE(moving) << "the commanded posture is reached in the end";
  }
}

TEST(SafeRobot, RHipYawPitchAlwaysEqualsLHipYawPitch) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  JointArray<double> q = mid_range_posture();
  for (int i = 0; i < 120; ++i) {
    q[LHipYawPitch] = -0.4 * std::sin(0.1 * i);
    q[RHipYawPitch] = i % 2 ? 0.7 : kNaN;  // ignored, whatever it says
    JointCommand command = command_at(q);
    command.stiffness[RHipYawPitch] = 0.0;
    const JointCommand& out = cycle(safe, robot, command);
    EXPECT_EQ(out.position_rad[RHipYawPitch], out.position_rad[LHipYawPitch]);
    EXPECT_EQ(out.stiffness[RHipYawPitch], out.stiffness[LHipYawPitch]);
  }
  EXPECT_EQ(safe.state(), SafetyState::kActive);
}

TEST(SafeRobot, StiffnessRampReachesOneAfterTheRampTimeAndNotBefore) {
  struct Case {
    double cycle_s, ramp_s;
  };
  for (Case c : {Case{0.02, 1.0}, Case{0.012, 1.0}, Case{0.02, 1.5}}) {
    SafetyRobot robot(c.cycle_s);
    SafetyConfig config;
    config.ramp_up_s = c.ramp_s;
    SafeRobot safe(robot, config);
    const JointCommand stand = command_at(mid_range_posture());
    double previous = -1.0;
    int first_full = -1;
    for (int n = 0; n < 400 && first_full < 0; ++n) {
      EXPECT_EQ(safe.state(), SafetyState::kRampingUp);
      const double k = testing::max_stiffness(cycle(safe, robot, stand));
      if (n == 0) {
        EXPECT_EQ(k, 0.0) << "stiffness starts at 0";
      }
      if (n > 0) {
        EXPECT_LE(k - previous, c.cycle_s / c.ramp_s + 1e-12) << "never faster";
      }
      if (n > 0) {
        EXPECT_GT(k, previous) << "rises every cycle";
      }
      if (k == 1.0) first_full = n;
      previous = k;
    }
    ASSERT_GE(first_full, 0);
    // Time from the first write (stiffness 0) to the first at stiffness 1.
    EXPECT_GE(first_full * c.cycle_s, c.ramp_s - 1e-9) << "dt " << c.cycle_s;
    EXPECT_LT((first_full - 1) * c.cycle_s, c.ramp_s) << "linear, not slower than asked";
    EXPECT_EQ(safe.state(), SafetyState::kActive);
  }
}

TEST(SafeRobot, RampsStiffnessDownOverAtLeastOneSecondAfterRequestStop) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  safe.request_stop();
  const JointCommand stand = command_at(mid_range_posture());
  double previous = 1.0;
  int cycles = 0;
  while (!safe.finished() && cycles < 500) {
    const double k = testing::max_stiffness(cycle(safe, robot, stand));
    ++cycles;
    EXPECT_LT(k, previous);
    EXPECT_LE(previous - k, robot.cycle_s() / 1.0 + 1e-12);
    if (!safe.finished()) {
      EXPECT_EQ(safe.state(), SafetyState::kRampingDown);
    }
    previous = k;
  }
  ASSERT_TRUE(safe.finished());
  EXPECT_EQ(safe.state(), SafetyState::kStopped);
  EXPECT_EQ(previous, 0.0);
  EXPECT_GE(cycles * robot.cycle_s(), 1.0 - 1e-9);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kNone);
  // It sat down on the way: the last posture is the protective crouch.
  const JointArray<double> crouch = crouch_posture();
  EXPECT_NEAR(robot.written.back().position_rad[LKneePitch], crouch[LKneePitch], 1e-12);
  // Stopped stays stopped and limp.
  EXPECT_EQ(testing::max_stiffness(cycle(safe, robot, stand)), 0.0);
  EXPECT_TRUE(safe.finished());
}

TEST(SafeRobot, StopSignalStartsTheRampDown) {
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, nullptr, &old_int);
  sigaction(SIGTERM, nullptr, &old_term);
  clear_stop_signal();
  install_stop_signal_handlers();

  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  std::raise(SIGTERM);
  EXPECT_TRUE(stop_signal_received());
  cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_EQ(safe.state(), SafetyState::kRampingDown);

  clear_stop_signal();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
}

struct SafetyTrigger {
  const char* name;
  void (*spoil)(SensorFrame&);
  SafetyReason reason;
  const char* text;
};

class SafeStateTrigger : public ::testing::TestWithParam<SafetyTrigger> {};

TEST_P(SafeStateTrigger, SwitchesToSafeAtOnceAndSaysWhy) {
  const SafetyTrigger& t = GetParam();
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  const JointArray<double> before = robot.written.back().position_rad;

  t.spoil(robot.next);
  safe.read();
  EXPECT_EQ(safe.state(), SafetyState::kSafe);
  EXPECT_EQ(safe.fault().reason, t.reason);
  EXPECT_EQ(safe.fault().text, t.text);

  // The write of the same cycle is already the safe one, whatever the controller asks.
  JointArray<double> wild{};
  for (const JointInfo& info : joint_table()) wild[info.joint] = info.upper_rad;
  safe.write(command_at(wild));
  const JointCommand& out = robot.written.back();
  EXPECT_EQ(testing::max_stiffness(out), 0.1);
  const JointArray<double> crouch = crouch_posture();
  for (const JointInfo& info : joint_table()) {
    const double change = out.position_rad[info.joint] - before[info.joint];
    const double toward = crouch[info.joint] - before[info.joint];
    EXPECT_LE(std::abs(change), info.urdf_velocity_radps * robot.cycle_s() * (1 + 1e-12));
    EXPECT_GE(change * toward, 0.0) << info.name << " moves toward the crouch";
  }
}

INSTANTIATE_TEST_SUITE_P(
    SafeRobot, SafeStateTrigger,
    ::testing::Values(
        SafetyTrigger{"fall_roll", [](SensorFrame& f) { f.torso_angle_rad[0] = -0.75; },
                      SafetyReason::kFallRoll, "fall detected: AngleX = -0.75 rad beyond -0.70"},
        SafetyTrigger{"fall_pitch", [](SensorFrame& f) { f.torso_angle_rad[1] = 0.81; },
                      SafetyReason::kFallPitch, "fall detected: AngleY = 0.81 rad beyond 0.70"},
        SafetyTrigger{"lost", [](SensorFrame& f) { f.status = FrameStatus::kLost; },
                      SafetyReason::kSensorLost, "sensor stream lost"},
        SafetyTrigger{"malformed", [](SensorFrame& f) { f.status = FrameStatus::kMalformed; },
                      SafetyReason::kSensorMalformed, "malformed sensor frame"},
        SafetyTrigger{"nan_angle", [](SensorFrame& f) { f.torso_angle_rad[1] = kNaN; },
                      SafetyReason::kSensorMalformed, "malformed sensor frame: AngleY = nan"},
        SafetyTrigger{"battery_critical",
                      [](SensorFrame& f) { f.status = FrameStatus::kBatteryCritical; },
                      SafetyReason::kBatteryCritical, "battery critical (reported by the robot)"},
        SafetyTrigger{"battery_low", [](SensorFrame& f) { f.battery_charge = 0.04; },
                      SafetyReason::kBatteryLow, "battery low: charge 0.04 below 0.10"}),
    [](const ::testing::TestParamInfo<SafetyTrigger>& info) {
      return std::string(info.param.name);
    });

TEST(SafeRobot, HoldsThePostureWhileTheStreamIsLost) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  const JointArray<double> held = robot.written.back().position_rad;
  robot.next.status = FrameStatus::kLost;
  for (int i = 0; i < 20; ++i) {
    const JointCommand& out = cycle(safe, robot, command_at(mid_range_posture()));
    EXPECT_EQ(out.position_rad, held) << "cycle " << i << ": no robot cycle, no step";
    EXPECT_LE(testing::max_stiffness(out), 0.1);
  }
}

TEST(SafeRobot, TiltWithinTheFallAngleIsNoFall) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  robot.next.torso_angle_rad = {0.69, -0.69};
  cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_EQ(safe.state(), SafetyState::kActive);
}

TEST(SafeRobot, SeveralConsecutiveMissingFramesAreAFault) {
  SafetyRobot robot;
  robot.auto_clock = false;
  SafeRobot safe(robot);
  const JointCommand stand = command_at(mid_range_posture());
  double t = 0.0;
  auto at = [&](double time_s) {
    robot.next.time_s = time_s;
    cycle(safe, robot, stand);
  };
  for (int i = 0; i < 10; ++i) at(t += 0.02);
  at(t += 3 * 0.02);  // two frames missing: tolerated
  at(t += 0.025);     // a late frame: tolerated
  EXPECT_EQ(safe.state(), SafetyState::kRampingUp);
  at(t += 4 * 0.02);  // three missing
  EXPECT_EQ(safe.state(), SafetyState::kSafe);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kFramesMissing);
  EXPECT_NE(safe.fault().text.find("3 consecutive sensor frames missing"), std::string::npos)
      << safe.fault().text;
}

TEST(SafeRobot, AFrameClockStandingStillIsAFault) {
  SafetyRobot robot;
  robot.auto_clock = false;
  robot.next.time_s = 5.0;
  SafeRobot safe(robot);
  const JointCommand stand = command_at(mid_range_posture());
  for (int i = 0; i < 3; ++i) cycle(safe, robot, stand);
  EXPECT_EQ(safe.state(), SafetyState::kRampingUp) << "two repeats tolerated";
  cycle(safe, robot, stand);
  EXPECT_EQ(safe.state(), SafetyState::kSafe);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kFramesMissing);
}

TEST(SafeRobot, SafeStateLatchesUntilReset) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  robot.next.torso_angle_rad[1] = 1.2;
  cycle(safe, robot, command_at(mid_range_posture()));
  robot.next.torso_angle_rad[1] = 0.0;  // upright again: still safe
  const JointArray<double> crouch = crouch_posture();
  for (int i = 0; i < 100; ++i) {
    const JointCommand& out = cycle(safe, robot, command_at(mid_range_posture()));
    EXPECT_EQ(safe.state(), SafetyState::kSafe);
    EXPECT_EQ(testing::max_stiffness(out), 0.1);
  }
  for (const JointInfo& info : joint_table()) {
    EXPECT_NEAR(robot.written.back().position_rad[info.joint], crouch[info.joint], 1e-12)
        << info.name << ": the protective posture is held";
  }
  EXPECT_EQ(safe.fault().reason, SafetyReason::kFallPitch);

  ASSERT_TRUE(safe.reset());
  EXPECT_EQ(safe.state(), SafetyState::kRampingUp);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kNone);
  const JointCommand& out = cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_NEAR(testing::max_stiffness(out), 0.1, 1e-12) << "ramps up again from the safe stiffness";
  run_until_active(safe, robot);
}

TEST(SafeRobot, ResetIsRefusedWhileTheFrameIsStillBad) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  robot.next.status = FrameStatus::kLost;
  cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_FALSE(safe.reset());
  EXPECT_EQ(safe.state(), SafetyState::kSafe);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kSensorLost);
}

TEST(SafeRobot, NonFiniteCommandIsNeverForwardedAndHoldsTheLastPosition) {
  for (bool in_stiffness : {false, true}) {
    SafetyRobot robot;
    SafeRobot safe(robot);
    run_until_active(safe, robot);
    const JointArray<double> held = robot.written.back().position_rad;
    JointCommand bad = command_at(mid_range_posture());
    (in_stiffness ? bad.stiffness : bad.position_rad)[LKneePitch] = kNaN;
    for (int i = 0; i < 20; ++i) {
      const JointCommand& out = cycle(safe, robot, bad);
      EXPECT_TRUE(all_finite(out));
      EXPECT_EQ(out.position_rad, held);
      EXPECT_EQ(testing::max_stiffness(out), 0.1);
    }
    EXPECT_EQ(safe.state(), SafetyState::kSafe);
    EXPECT_EQ(safe.fault().reason, SafetyReason::kNonFiniteCommand);
    EXPECT_EQ(safe.fault().text, std::string("non-finite command: LKneePitch ") +
                                     (in_stiffness ? "stiffness" : "position") + " = nan");
  }
}

TEST(SafeRobot, ARobotFoundFallenAtStartIsNeverStiffened) {
  SafetyRobot robot;
  robot.next.torso_angle_rad[1] = -1.5;  // lying on its back
  SafeRobot safe(robot);
  for (int i = 0; i < 100; ++i) {
    const JointCommand& out = cycle(safe, robot, command_at(mid_range_posture()));
    EXPECT_EQ(testing::max_stiffness(out), 0.0);
  }
  EXPECT_EQ(safe.state(), SafetyState::kSafe);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kFallPitch);
}

TEST(SafeRobot, MovesToTheCrouchAtTheRateLimitOfTheSlowestJoint) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  robot.next.status = FrameStatus::kMalformed;  // frames still arrive: each cycle is the robot's
  JointArray<double> previous = robot.written.back().position_rad;
  const JointArray<double> crouch = crouch_posture();
  for (int i = 0; i < 100; ++i) {
    const JointArray<double> out = cycle(safe, robot, command_at(mid_range_posture())).position_rad;
    double worst_ratio = 0.0;  // largest change as a fraction of its joint's limit
    bool arrived = true;
    for (const JointInfo& info : joint_table()) {
      const double step = info.urdf_velocity_radps * robot.cycle_s();
      worst_ratio = std::max(worst_ratio, std::abs(out[info.joint] - previous[info.joint]) / step);
      if (std::abs(out[info.joint] - crouch[info.joint]) > 1e-12) arrived = false;
    }
    if (arrived) break;
    EXPECT_NEAR(worst_ratio, 1.0, 1e-9) << "cycle " << i << ": on the way, one joint at its limit";
    previous = out;
  }
  EXPECT_EQ(robot.written.back().position_rad[LKneePitch], crouch[LKneePitch]);
}

TEST(SafeRobot, StopFromTheSafeStateFinishesAndKeepsTheReason) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  robot.next.battery_charge = 0.02;
  cycle(safe, robot, command_at(mid_range_posture()));
  ASSERT_EQ(safe.state(), SafetyState::kSafe);
  safe.request_stop();
  int cycles = 0;
  while (!safe.finished() && cycles < 500) {
    EXPECT_LE(testing::max_stiffness(cycle(safe, robot, command_at(mid_range_posture()))), 0.1);
    ++cycles;
  }
  EXPECT_TRUE(safe.finished());
  EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kBatteryLow);
}

TEST(SafeRobot, FaultDuringRampDownCapsStiffnessButStillFinishes) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  run_until_active(safe, robot);
  safe.request_stop();
  for (int i = 0; i < 5; ++i) cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_GT(testing::max_stiffness(robot.written.back()), 0.5);
  robot.next.torso_angle_rad[0] = 0.9;
  EXPECT_LE(testing::max_stiffness(cycle(safe, robot, command_at(mid_range_posture()))), 0.1);
  EXPECT_EQ(safe.fault().reason, SafetyReason::kFallRoll);
  for (int i = 0; i < 500 && !safe.finished(); ++i)
    cycle(safe, robot, command_at(mid_range_posture()));
  EXPECT_TRUE(safe.finished());
}

TEST(SafeRobot, RejectsUnsafeConfigurations) {
  SafetyRobot robot;
  SafetyConfig short_ramp;
  short_ramp.ramp_up_s = 0.5;
  EXPECT_THROW(SafeRobot(robot, short_ramp), InputError);
  SafetyConfig short_stop;
  short_stop.ramp_down_s = 0.99;
  EXPECT_THROW(SafeRobot(robot, short_stop), InputError);
  SafetyConfig bad_posture;
  bad_posture.protective_posture_rad[LKneePitch] = 2.5;
  try {
    SafeRobot unused(robot, bad_posture);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LKneePitch"), std::string::npos) << e.what();
  }
  SafetyConfig bad_stiffness;
  bad_stiffness.safe_stiffness = kNaN;
  EXPECT_THROW(SafeRobot(robot, bad_stiffness), InputError);
  EXPECT_NO_THROW(validate(SafetyConfig{}));
}

TEST(SafeRobot, WriteBeforeReadIsAProgrammingError) {
  SafetyRobot robot;
  SafeRobot safe(robot);
  EXPECT_THROW(safe.write(command_at(mid_range_posture())), std::logic_error);
  EXPECT_TRUE(robot.written.empty());
}

}  // namespace
}  // namespace gaitcoach
