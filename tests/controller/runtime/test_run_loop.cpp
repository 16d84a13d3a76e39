// The run loop of `gaitcoach run` against a fake robot: how a run ends for each reason, what it
// shows on the LEDs, and what it records. The safety layer's own rules (limits, ramps, each
// trigger's detection) are tested in test_safety.cpp.
#include "controller/runtime/run_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <limits>
#include <memory>
#include <vector>

#include "controller/loop/trial_record.hpp"
#include "controller/runtime/safety_leds.hpp"
#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

JointArray<double> bent_posture() {
  JointArray<double> q{};
  q[LHipPitch] = q[RHipPitch] = -0.3;
  q[LKneePitch] = q[RKneePitch] = 0.6;
  q[LAnklePitch] = q[RAnklePitch] = -0.3;
  q[LShoulderPitch] = q[RShoulderPitch] = 1.4;
  q[LElbowRoll] = -0.5;
  q[RElbowRoll] = 0.5;
  return q;
}

// Stands in for the simulation or the LoLA client. `spoil` may change the frame of read n.
class LoopRobot : public RobotInterface {
 public:
  explicit LoopRobot(double cycle_s) : cycle_s_(cycle_s) {}
  SensorFrame read() override {
    SensorFrame frame;
    frame.time_s = static_cast<double>(reads) * cycle_s_;
    frame.joint_position_rad = bent_posture();
    if (spoil) spoil(reads, frame);
    ++reads;
    return frame;
  }
  void write(const JointCommand& command) override { written.push_back(command); }
  double cycle_s() const override { return cycle_s_; }

  std::function<void(int, SensorFrame&)> spoil;
  int reads = 0;
  std::vector<JointCommand> written;

 private:
  double cycle_s_;
};

// A policy whose controller commands a posture and counts its steps; `on_step` may act at a
// given step (raise a signal, set a stop flag, return NaN).
struct Probe {
  double started_with_cycle_s = 0.0;
  int steps = 0;
  std::function<void(int, JointCommand&)> on_step;
};

class ProbePolicy : public WalkPolicy {
 public:
  ProbePolicy(Probe& probe, JointArray<double> target) : probe_(probe), target_(target) {}
  std::string name() const override { return "probe"; }
  std::unique_ptr<CycleController> start(double cycle_s) const override {
    probe_.started_with_cycle_s = cycle_s;
    return std::make_unique<Controller>(probe_, target_);
  }

 private:
  class Controller : public CycleController {
   public:
    Controller(Probe& probe, JointArray<double> target) : probe_(probe), target_(target) {}
    JointCommand step(const SensorFrame&) override {
      JointCommand c;
      c.position_rad = target_;
      c.stiffness.fill(1.0);
      if (probe_.on_step) probe_.on_step(probe_.steps, c);
      ++probe_.steps;
      return c;
    }
    int cycle_position() const override { return 0; }

   private:
    Probe& probe_;
    JointArray<double> target_;
  };
  Probe& probe_;
  JointArray<double> target_;
};

// The cycles the robot held its first posture while stiffness ramped up: up to and including
// the first at full stiffness.
long hold_cycles(const LoopRobot& robot) {
  for (std::size_t n = 0; n < robot.written.size(); ++n) {
    if (testing::max_stiffness(robot.written[n]) == 1.0) return static_cast<long>(n) + 1;
  }
  return static_cast<long>(robot.written.size());
}

JointArray<double> bent_knees() {
  JointArray<double> q = bent_posture();
  q[LKneePitch] = q[RKneePitch] = 0.9;
  return q;
}

TEST(RunLoop, WalksForTheSecondsOfRobotTimeThenRampsDownToZero) {
  for (double cycle_s : {0.02, 0.012}) {
    LoopRobot robot(cycle_s);
    Probe probe;
    ProbePolicy policy(probe, bent_knees());
    RunOptions options;
    options.seconds = 2.0;
    const RunSummary s = run_policy(robot, policy, options);

    EXPECT_EQ(s.end, RunEnd::kDuration);
    EXPECT_EQ(probe.started_with_cycle_s, cycle_s) << "the control rate is the robot's";
    EXPECT_EQ(s.cycle_s, cycle_s);
    EXPECT_GE(s.walked_s(), 2.0 - 1e-9);
    EXPECT_LT(s.walked_s() - cycle_s, 2.0) << "not a cycle more than asked";
    const long held = hold_cycles(robot);
    EXPECT_GE(held * cycle_s, 1.0) << "stiffness ramps up over at least 1 s";
    EXPECT_EQ(probe.steps, s.walk_cycles - held)
        << "the controller is asked once per cycle after the ramp-up";
    for (long n = 0; n < held; ++n) {
      EXPECT_EQ(robot.written[n].position_rad, bent_posture()) << "held while ramping up, " << n;
    }
    EXPECT_GE(s.stop_s(), 1.0 - 1e-9) << "stiffness ramps down over at least 1 s";
    EXPECT_EQ(static_cast<long>(robot.written.size()), s.walk_cycles + s.stop_cycles);
    EXPECT_EQ(testing::max_stiffness(robot.written[s.walk_cycles - 1]), 1.0)
        << "walking at full stiffness";
    EXPECT_NEAR(robot.written[s.walk_cycles - 1].position_rad[LKneePitch], 0.9, 1e-12)
        << "the controller's posture was followed";
    EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0) << "the run ends limp";
    EXPECT_EQ(s.fault.reason, SafetyReason::kNone);
    EXPECT_NE(s.why().find("2.0"), std::string::npos) << s.why();
    EXPECT_NE(s.why().find("elapsed"), std::string::npos) << s.why();
  }
}

struct StopTrigger {
  const char* name;
  void (*spoil)(SensorFrame&);
  SafetyReason reason;
};

void PrintTo(const StopTrigger& t, std::ostream* os) {
  *os << t.name;
}

class RunLoopTrigger : public ::testing::TestWithParam<StopTrigger> {};

// The run that meets a fault stops walking in that very cycle, holds the safe stiffness, ramps
// down from there to 0 and reports the safety layer's sentence.
TEST_P(RunLoopTrigger, EndsTheRunInTheSafeStateAndSaysWhy) {
  const StopTrigger& t = GetParam();
  constexpr int kFaultAt = 150;  // after the 1 s ramp-up, walking at full stiffness
  LoopRobot robot(0.012);
  robot.spoil = [&t](int n, SensorFrame& f) {
    if (n >= kFaultAt) t.spoil(f);
  };
  Probe probe;
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;
  options.seconds = 60.0;
  const RunSummary s = run_policy(robot, policy, options);

  EXPECT_EQ(s.end, RunEnd::kSafeState);
  EXPECT_EQ(s.fault.reason, t.reason);
  EXPECT_EQ(s.walk_cycles, kFaultAt + 1) << "the cycle that found the fault is the last walked";
  EXPECT_EQ(probe.steps, kFaultAt - hold_cycles(robot))
      << "the controller is not asked once the fault is found";
  EXPECT_NE(s.why().find(s.fault.text), std::string::npos) << s.why();
  EXPECT_FALSE(s.fault.text.empty());
  ASSERT_EQ(static_cast<long>(robot.written.size()), s.walk_cycles + s.stop_cycles);
  EXPECT_EQ(testing::max_stiffness(robot.written[kFaultAt - 1]), 1.0);
  for (std::size_t n = kFaultAt; n < robot.written.size(); ++n) {
    EXPECT_LE(testing::max_stiffness(robot.written[n]), 0.1) << "cycle " << n;
  }
  EXPECT_EQ(testing::max_stiffness(robot.written[kFaultAt]), 0.1) << "the safe stiffness at once";
  EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0);
  EXPECT_GE(s.stop_s(), 1.0 - 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    RunLoop, RunLoopTrigger,
    ::testing::Values(StopTrigger{"fall", [](SensorFrame& f) { f.torso_angle_rad[1] = 1.2; },
                                  SafetyReason::kFallPitch},
                      StopTrigger{"lost", [](SensorFrame& f) { f.status = FrameStatus::kLost; },
                                  SafetyReason::kSensorLost},
                      StopTrigger{"malformed",
                                  [](SensorFrame& f) { f.status = FrameStatus::kMalformed; },
                                  SafetyReason::kSensorMalformed},
                      StopTrigger{"battery_critical",
                                  [](SensorFrame& f) { f.status = FrameStatus::kBatteryCritical; },
                                  SafetyReason::kBatteryCritical},
                      StopTrigger{"battery_low", [](SensorFrame& f) { f.battery_charge = 0.05; },
                                  SafetyReason::kBatteryLow}),
    [](const ::testing::TestParamInfo<StopTrigger>& info) { return std::string(info.param.name); });

TEST(RunLoop, ANonFiniteCommandEndsTheRunWithoutEverBeingSent) {
  LoopRobot robot(0.012);
  Probe probe;
  probe.on_step = [](int n, JointCommand& c) {
    if (n == 100) c.position_rad[LHipRoll] = std::numeric_limits<double>::quiet_NaN();
  };
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;
  options.seconds = 60.0;
  const RunSummary s = run_policy(robot, policy, options);
  EXPECT_EQ(s.end, RunEnd::kSafeState);
  EXPECT_EQ(s.fault.reason, SafetyReason::kNonFiniteCommand);
  EXPECT_EQ(probe.steps, 101);
  for (const JointCommand& c : robot.written) {
    for (double q : c.position_rad) ASSERT_TRUE(std::isfinite(q));
  }
  EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0);
}

TEST(RunLoop, StopSignalEndsTheRunWithAControlledRampDown) {
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, nullptr, &old_int);
  sigaction(SIGTERM, nullptr, &old_term);
  clear_stop_signal();
  install_stop_signal_handlers();

  LoopRobot robot(0.012);
  Probe probe;
  probe.on_step = [](int n, JointCommand&) {
    if (n == 200) std::raise(SIGINT);  // Ctrl-C while walking
  };
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;  // no time limit: only the signal ends it
  const RunSummary s = run_policy(robot, policy, options);

  clear_stop_signal();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  EXPECT_EQ(s.end, RunEnd::kStopSignal);
  EXPECT_EQ(s.walk_cycles, hold_cycles(robot) + 200) << "the signal came during that write";
  EXPECT_GE(s.stop_s(), 1.0 - 1e-9);
  EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0);
  EXPECT_NE(s.why().find("SIGINT"), std::string::npos) << s.why();
}

TEST(RunLoop, AStopRequestFromAnotherThreadEndsTheRunLikeASignal) {
  LoopRobot robot(0.02);
  std::atomic<bool> stop{false};
  Probe probe;
  probe.on_step = [&stop](int n, JointCommand&) {
    if (n == 60) stop.store(true);
  };
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;
  options.stop = &stop;
  const RunSummary s = run_policy(robot, policy, options);
  EXPECT_EQ(s.end, RunEnd::kStopRequest);
  EXPECT_EQ(s.walk_cycles, hold_cycles(robot) + 61);
  EXPECT_EQ(testing::max_stiffness(robot.written.back()), 0.0);
}

TEST(RunLoop, ShowsGreenWhileWalkingRedFromTheFaultOnAndBlueWhenAskedToStop) {
  for (bool fault : {false, true}) {
    LoopRobot robot(0.012);
    if (fault) {
      robot.spoil = [](int n, SensorFrame& f) {
        if (n >= 120) f.torso_angle_rad[0] = -0.9;
      };
    }
    Probe probe;
    ProbePolicy policy(probe, bent_knees());
    RunOptions options;
    options.seconds = 2.0;
    std::vector<LolaLedState> shown;
    options.show_state = [&shown](SafetyState state, SafetyReason reason) {
      shown.push_back(lola_led_state(state, reason));
    };
    const RunSummary s = run_policy(robot, policy, options);
    ASSERT_EQ(static_cast<long>(shown.size()), s.walk_cycles + s.stop_cycles)
        << "once per cycle, before the command is sent";
    const long walked = fault ? 120 : s.walk_cycles;
    for (long n = 0; n < walked; ++n) EXPECT_EQ(shown[n], LolaLedState::kWalking) << n;
    const LolaLedState after = fault ? LolaLedState::kSafe : LolaLedState::kIdle;
    for (std::size_t n = walked; n < shown.size(); ++n) EXPECT_EQ(shown[n], after) << n;
  }
}

TEST(RunLoop, LedStateOfEverySafetyState) {
  EXPECT_EQ(lola_led_state(SafetyState::kRampingUp, SafetyReason::kNone), LolaLedState::kWalking);
  EXPECT_EQ(lola_led_state(SafetyState::kActive, SafetyReason::kNone), LolaLedState::kWalking);
  EXPECT_EQ(lola_led_state(SafetyState::kSafe, SafetyReason::kFallRoll), LolaLedState::kSafe);
  EXPECT_EQ(lola_led_state(SafetyState::kRampingDown, SafetyReason::kNone), LolaLedState::kIdle);
  EXPECT_EQ(lola_led_state(SafetyState::kStopped, SafetyReason::kNone), LolaLedState::kIdle);
  // A ramp-down after a fault stays red to the end.
  EXPECT_EQ(lola_led_state(SafetyState::kRampingDown, SafetyReason::kSensorLost),
            LolaLedState::kSafe);
  EXPECT_EQ(lola_led_state(SafetyState::kStopped, SafetyReason::kBatteryLow), LolaLedState::kSafe);
}

TEST(RunLoop, RecordsEveryCycleWithWhatWasSentAndWhatWasMeasured) {
  LoopRobot robot(0.012);
  robot.spoil = [](int n, SensorFrame& f) { f.joint_position_rad[LHipRoll] = 0.001 * n; };
  Probe probe;
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;
  options.seconds = 1.5;
  std::vector<TrialRecord> cycles;
  options.record = [&cycles](const TrialRecord& c) { cycles.push_back(c); };
  const RunSummary s = run_policy(robot, policy, options);
  ASSERT_EQ(cycles.size(), robot.written.size());
  for (std::size_t n = 0; n < cycles.size(); ++n) {
    EXPECT_EQ(cycles[n].cycle, static_cast<long>(n));
    EXPECT_EQ(cycles[n].time_s, static_cast<double>(n) * 0.012);
    ASSERT_TRUE(cycles[n].command);
    EXPECT_EQ(cycles[n].command->position_rad, robot.written[n].position_rad);
    EXPECT_EQ(cycles[n].command->stiffness, robot.written[n].stiffness);
    EXPECT_EQ(cycles[n].measured_rad[LHipRoll], 0.001 * static_cast<double>(n));
  }
  EXPECT_EQ(cycles.front().safety, SafetyState::kRampingUp);
  EXPECT_EQ(cycles.back().safety, SafetyState::kStopped);

  const CsvTable table = trial_table(cycles, TrialCsv::kRun);
  ASSERT_EQ(table.rows.size(), cycles.size());
  EXPECT_EQ(table.columns.size(), 4u + 2u * kJointCount);
  const std::size_t cmd_knee = table.column("cmd_LKneePitch_rad");
  const std::size_t meas_roll = table.column("meas_LHipRoll_rad");
  const std::size_t state = table.column("safety_state");
  const std::size_t stiffness = table.column("stiffness_max");
  for (std::size_t n = 0; n < cycles.size(); ++n) {
    EXPECT_EQ(table.rows[n][stiffness], testing::max_stiffness(robot.written[n])) << n;
  }
  const std::size_t last_walk = static_cast<std::size_t>(s.walk_cycles - 1);
  EXPECT_EQ(table.rows[last_walk][cmd_knee], robot.written[last_walk].position_rad[LKneePitch]);
  EXPECT_EQ(table.rows[7][meas_roll], 0.007);
  EXPECT_EQ(table.rows.back()[state], static_cast<double>(static_cast<int>(SafetyState::kStopped)));
}

TEST(RunLoop, RejectsANegativeWalkingTime) {
  LoopRobot robot(0.012);
  Probe probe;
  ProbePolicy policy(probe, bent_knees());
  RunOptions options;
  options.seconds = -1.0;
  EXPECT_THROW(run_policy(robot, policy, options), InputError);
  EXPECT_TRUE(robot.written.empty()) << "nothing sent to the robot";
}

}  // namespace
}  // namespace gaitcoach
