// The run loop driving a LoLA robot, played by hand on the other end of the socket: the LEDs of
// every answer show the safety state, and a robot that goes away stops the run.
#include <gtest/gtest.h>

#include <optional>
#include <thread>

#include "controller/playback/playback.hpp"
#include "controller/runtime/run_loop.hpp"
#include "controller/runtime/safety_leds.hpp"
#include "robot/lola_client.hpp"
#include "robot/lola_convert.hpp"
#include "tests/robot/lola_test_robot.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kCharge = 0.5;  // exact in float32: the ears show it unchanged

LolaSensorMessage upright_message() {
  SensorFrame f;
  f.joint_position_rad = testing::stepping_cycle().at(0);
  f.accelerometer_mps2 = {0.0, 0.0, 9.81};
  f.battery_charge = kCharge;
  JointArray<double> stiffness{};
  return lola_sensor_from_frame(f, stiffness, LolaRobotConfig{});
}

struct LolaRun {
  explicit LolaRun(const std::string& name)
      : path(testing::temp_dir(name) / "robocup"), robot(path), policy(testing::stepping_cycle()) {
    LolaClientOptions options;
    options.socket_path = path;
    options.read_timeout_s = 10.0;  // the test answers by hand: slow is not lost
    options.log = [](const std::string&) {};
    client.emplace(options);
    EXPECT_TRUE(robot.accept());
    run_options.show_state = [this](SafetyState state, SafetyReason fault) {
      client->set_led_state(lola_led_state(state, fault));
    };
    runner = std::thread([this] { summary = run_policy(*client, policy, run_options); });
  }
  ~LolaRun() {
    // A test that failed half-way leaves the run waiting for frames: closing makes it lost.
    robot.close();
    if (runner.joinable()) runner.join();
  }
  // Sends one sensor message and returns the controller's answer to it.
  LolaActuatorMessage cycle(const LolaSensorMessage& m) {
    robot.send(encode_lola_sensor_message(m));
    return robot.answer().value_or(LolaActuatorMessage{});
  }
  RunSummary finish() {
    robot.close();
    runner.join();
    return summary;
  }

  std::filesystem::path path;
  testing::HandRobot robot;
  OpenLoopPolicy policy;
  std::optional<LolaClient> client;
  RunOptions run_options;
  RunSummary summary;
  std::thread runner;
};

float max_of(const LolaJointArray<float>& a) {
  float m = 0.0f;
  for (float v : a) m = std::max(m, v);
  return m;
}

TEST(RunOnLola, EyesAreGreenWhileWalkingAndRedFromTheFallOn) {
  LolaRun run("run-lola-leds");
  const LolaSensorMessage upright = upright_message();
  for (int n = 0; n < 100; ++n) {
    const LolaActuatorMessage a = run.cycle(upright);
    ASSERT_EQ(a.leds, lola_leds(LolaLedState::kWalking, kCharge)) << "answer " << n;
  }
  LolaSensorMessage fallen = upright;
  fallen.angles_rad[1] = 1.1f;  // on its face
  for (int n = 0; n < 10; ++n) {
    const LolaActuatorMessage a = run.cycle(fallen);
    EXPECT_EQ(a.leds, lola_leds(LolaLedState::kSafe, kCharge))
        << "answer " << n << " after the fall";
    EXPECT_LE(max_of(a.stiffness), 0.1f) << "answer " << n << " after the fall";
  }
  const RunSummary s = run.finish();
  EXPECT_EQ(s.end, RunEnd::kSafeState);
  EXPECT_EQ(s.fault.reason, SafetyReason::kFallPitch);
  EXPECT_EQ(s.walk_cycles, 101);
}

TEST(RunOnLola, ARobotThatGoesAwayStopsTheRunAsALostStream) {
  LolaRun run("run-lola-gone");
  const LolaSensorMessage upright = upright_message();
  for (int n = 0; n < 20; ++n) run.cycle(upright);
  const RunSummary s = run.finish();  // the socket closes under the controller
  EXPECT_EQ(s.end, RunEnd::kSafeState);
  EXPECT_EQ(s.fault.reason, SafetyReason::kSensorLost);
  EXPECT_GE(s.stop_s(), 1.0 - 1e-9);
}

}  // namespace
}  // namespace gaitcoach
