#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "robot/error.hpp"
#include "robot/lola_client.hpp"
#include "robot/lola_convert.hpp"
#include "tests/robot/lola_test_messages.hpp"
#include "tests/robot/lola_test_robot.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::distinct_sensor_message;
using testing::HandRobot;

struct Rig {
  explicit Rig(const std::string& name, double read_timeout_s = 1.0)
      : path(testing::temp_dir(name) / "robocup"), robot(path) {
    LolaClientOptions options;
    options.socket_path = path;
    options.read_timeout_s = read_timeout_s;
    options.log = [this](const std::string& line) { log.push_back(line); };
    client.emplace(options);
    EXPECT_TRUE(robot.accept());
  }
  std::filesystem::path path;
  HandRobot robot;
  std::vector<std::string> log;
  std::optional<LolaClient> client;
};

LolaSensorMessage message_with_position(float value) {
  LolaSensorMessage m = distinct_sensor_message();
  m.position_rad[0] = value;
  return m;
}

JointCommand command(double position_rad, double stiffness) {
  JointCommand c;
  c.position_rad.fill(position_rad);
  c.stiffness.fill(stiffness);
  return c;
}

TEST(LolaClient, ReadsAFrameAndAnswersWithTheCommandAndLeds) {
  Rig rig("lola-client-basic");
  const LolaSensorMessage m = distinct_sensor_message();
  rig.robot.send(encode_lola_sensor_message(m));
  const SensorFrame f = rig.client->read();
  ASSERT_EQ(f.status, FrameStatus::kOk);
  EXPECT_EQ(f.time_s, 0.0);
  EXPECT_EQ(f.joint_position_rad[LKneePitch], m.position_rad[*lola_from_joint(LKneePitch)]);
  EXPECT_EQ(f.accelerometer_mps2[2], -m.accelerometer_raw_mps2[2]);

  rig.client->set_led_state(LolaLedState::kWalking);
  JointCommand c = command(0.0, 0.8);
  c.position_rad[RAnklePitch] = -0.375;
  rig.client->write(c);
  const auto answer = rig.robot.answer();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->position_rad[*lola_from_joint(RAnklePitch)], -0.375f);
  EXPECT_EQ(answer->stiffness[3], 0.8f);
  EXPECT_EQ(answer->leds, lola_leds(LolaLedState::kWalking, m.battery[0]));
  EXPECT_EQ(rig.client->cycle_s(), 0.012);

  rig.robot.send(encode_lola_sensor_message(m));
  EXPECT_EQ(rig.client->read().time_s, 0.012);
  const LolaClientStats s = rig.client->stats();
  EXPECT_EQ(s.messages, 2u);
  EXPECT_EQ(s.commands_sent, 1u);
  EXPECT_EQ(s.fallbacks_sent, 0u);
}

TEST(LolaClient, LateComputationGetsTheLastSafeCommandSentWithoutWaiting) {
  Rig rig("lola-client-late");
  const LolaSensorMessage first = message_with_position(0.25f);
  rig.robot.send(encode_lola_sensor_message(first));
  ASSERT_EQ(rig.client->read().status, FrameStatus::kOk);
  // The controller is still computing when the next cycle's message arrives: the client answers
  // the first message itself. Nothing was written yet, so it holds what was measured.
  rig.robot.send(encode_lola_sensor_message(message_with_position(0.5f)));
  auto answer = rig.robot.answer();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->position_rad, first.position_rad);
  EXPECT_EQ(answer->stiffness, first.stiffness);

  // The late write answers the second message.
  rig.client->write(command(0.125, 0.75));
  answer = rig.robot.answer();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->position_rad[0], 0.125f);

  // Message 2 was answered by that write; message 3 goes unanswered until message 4 arrives,
  // and its fallback is now the last command written.
  EXPECT_EQ(rig.client->read().joint_position_rad[HeadYaw], 0.5f);
  rig.robot.send(encode_lola_sensor_message(message_with_position(0.75f)));
  rig.robot.send(encode_lola_sensor_message(message_with_position(1.0f)));
  answer = rig.robot.answer();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->position_rad[0], 0.125f);
  EXPECT_EQ(answer->stiffness[0], 0.75f);
  EXPECT_EQ(rig.client->stats().fallbacks_sent, 2u);
}

TEST(LolaClient, ReadReturnsTheNewestMessageAndCountsTheSkipped) {
  Rig rig("lola-client-newest");
  rig.robot.send(encode_lola_sensor_message(message_with_position(0.25f)));
  rig.robot.send(encode_lola_sensor_message(message_with_position(0.5f)));
  // The fallback for the first message proves the client has seen the second.
  ASSERT_TRUE(rig.robot.answer().has_value());
  const SensorFrame f = rig.client->read();
  EXPECT_EQ(f.joint_position_rad[HeadYaw], 0.5f);
  EXPECT_EQ(f.time_s, 0.012);
  EXPECT_EQ(rig.client->stats().frames_skipped, 1u);
}

TEST(LolaClient, TornMessageIsReassembled) {
  Rig rig("lola-client-torn");
  const auto bytes = encode_lola_sensor_message(message_with_position(0.625f));
  rig.robot.send(std::span(bytes).first(7));
  rig.robot.send(std::span(bytes).subspan(7, 500));
  rig.robot.send(std::span(bytes).subspan(507));
  const SensorFrame f = rig.client->read();
  ASSERT_EQ(f.status, FrameStatus::kOk);
  EXPECT_EQ(f.joint_position_rad[HeadYaw], 0.625f);
}

TEST(LolaClient, GarbageIsMalformedAndLoggedOncePerKind) {
  Rig rig("lola-client-garbage");
  const std::vector<std::uint8_t> garbage(kLolaSensorMessageBytes, 0xc1);
  const auto good = encode_lola_sensor_message(message_with_position(0.25f));
  rig.robot.send(garbage);
  EXPECT_EQ(rig.client->read().status, FrameStatus::kMalformed);
  rig.robot.send(good);
  const SensorFrame f = rig.client->read();
  EXPECT_EQ(f.status, FrameStatus::kOk);
  rig.robot.send(garbage);
  const SensorFrame bad = rig.client->read();
  EXPECT_EQ(bad.status, FrameStatus::kMalformed);
  // A malformed frame carries the last good readings, never invented ones.
  EXPECT_EQ(bad.joint_position_rad, f.joint_position_rad);
  rig.robot.send(good);
  EXPECT_EQ(rig.client->read().status, FrameStatus::kOk);

  ASSERT_EQ(rig.log.size(), 1u);
  EXPECT_NE(rig.log[0].find("LoLA sensor message"), std::string::npos) << rig.log[0];
  EXPECT_EQ(rig.client->stats().malformed, 2u);
}

TEST(LolaClient, NanInAMessageIsMalformedAndNamesTheKey) {
  Rig rig("lola-client-nan");
  LolaSensorMessage m = distinct_sensor_message();
  m.fsr_kg[5] = 4321.0f;
  auto bytes = encode_lola_sensor_message(m);
  testing::put_float_bits(bytes, testing::find_float(bytes, 4321.0f), 0x7fc00000u);
  rig.robot.send(bytes);
  EXPECT_EQ(rig.client->read().status, FrameStatus::kMalformed);
  ASSERT_EQ(rig.log.size(), 1u);
  EXPECT_NE(rig.log[0].find("\"FSR\""), std::string::npos) << rig.log[0];
}

TEST(LolaClient, AStreamThatStopsOrClosesIsLost) {
  Rig rig("lola-client-lost", /*read_timeout_s=*/0.02);
  rig.robot.send(encode_lola_sensor_message(message_with_position(0.25f)));
  EXPECT_EQ(rig.client->read().status, FrameStatus::kOk);
  const SensorFrame stopped = rig.client->read();
  EXPECT_EQ(stopped.status, FrameStatus::kLost);
  EXPECT_EQ(stopped.joint_position_rad[HeadYaw], 0.25f);
  rig.robot.close();
  EXPECT_EQ(rig.client->read().status, FrameStatus::kLost);
  // Harmless on a closed socket; the failed send marks the client disconnected, if the reader
  // has not already.
  rig.client->write(command(0.0, 0.0));
  EXPECT_FALSE(rig.client->stats().connected);
  EXPECT_EQ(rig.client->stats().lost_reads, 2u);
}

TEST(LolaClient, LowBatteryIsCritical) {
  Rig rig("lola-client-battery");
  LolaSensorMessage m = distinct_sensor_message();
  m.battery[0] = 0.05f;
  rig.robot.send(encode_lola_sensor_message(m));
  const SensorFrame f = rig.client->read();
  EXPECT_EQ(f.status, FrameStatus::kBatteryCritical);
  EXPECT_EQ(f.battery_charge, 0.05f);
}

TEST(LolaClient, NobodyListeningIsAnInputError) {
  LolaClientOptions options;
  options.socket_path = testing::temp_dir("lola-client-none") / "robocup";
  EXPECT_THROW(LolaClient client(options), InputError);
  options.socket_path = std::string(200, 'x');
  EXPECT_THROW(LolaClient client(options), InputError);
  options.read_timeout_s = std::nan("");
  EXPECT_THROW(LolaClient client(options), InputError);
}

}  // namespace
}  // namespace gaitcoach
