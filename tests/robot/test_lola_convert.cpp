#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string_view>

#include "robot/lola_convert.hpp"
#include "robot/lola_leds.hpp"
#include "tests/robot/lola_test_messages.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// LoLA's joint order as nao-facts.md documents it.
constexpr std::array<std::string_view, 25> kDocumentedLolaOrder{
    "HeadYaw",    "HeadPitch",   "LShoulderPitch", "LShoulderRoll",  "LElbowYaw",
    "LElbowRoll", "LWristYaw",   "LHipYawPitch",   "LHipRoll",       "LHipPitch",
    "LKneePitch", "LAnklePitch", "LAnkleRoll",     "RHipRoll",       "RHipPitch",
    "RKneePitch", "RAnklePitch", "RAnkleRoll",     "RShoulderPitch", "RShoulderRoll",
    "RElbowYaw",  "RElbowRoll",  "RWristYaw",      "LHand",          "RHand"};

TEST(LolaConvert, AValueInEachLolaSlotArrivesInTheDocumentedJoint) {
  for (int k = 0; k < kLolaJointCount; ++k) {
    LolaSensorMessage m;
    m.position_rad[static_cast<std::size_t>(k)] = 0.75f;
    const SensorFrame f = sensor_frame_from_lola(m, 0.0);
    const Joint expected = *joint_by_name(kDocumentedLolaOrder[static_cast<std::size_t>(k)]);
    for (int j = 0; j < kJointCount; ++j) {
      const bool here = j == expected || (expected == LHipYawPitch && j == RHipYawPitch);
      EXPECT_EQ(f.joint_position_rad[static_cast<std::size_t>(j)], here ? 0.75 : 0.0)
          << "LoLA slot " << k << ", joint " << joint_name(static_cast<Joint>(j));
    }
  }
}

TEST(LolaConvert, AJointCommandLandsInTheDocumentedLolaSlot) {
  for (int k = 0; k < kLolaJointCount; ++k) {
    const Joint joint = *joint_by_name(kDocumentedLolaOrder[static_cast<std::size_t>(k)]);
    JointCommand c;
    c.position_rad[joint] = -0.5;
    c.stiffness[joint] = 0.6;
    const LolaActuatorMessage m = lola_actuator_from_command(c, LolaLeds{});
    for (std::size_t slot = 0; slot < 25; ++slot) {
      EXPECT_EQ(m.position_rad[slot], slot == static_cast<std::size_t>(k) ? -0.5f : 0.0f)
          << joint_name(joint) << " in slot " << slot;
      EXPECT_EQ(m.stiffness[slot], slot == static_cast<std::size_t>(k) ? 0.6f : 0.0f);
    }
    // And back, as the server reads it.
    const JointCommand back = command_from_lola(m);
    EXPECT_EQ(back.position_rad[joint], -0.5f);
  }
}

TEST(LolaConvert, RHipYawPitchFollowsLHipYawPitch) {
  JointCommand c;
  c.position_rad[RHipYawPitch] = 0.3;  // not a motor of its own: ignored
  c.position_rad[LHipYawPitch] = -0.2;
  const LolaActuatorMessage m = lola_actuator_from_command(c, LolaLeds{});
  EXPECT_EQ(m.position_rad[*lola_from_joint(LHipYawPitch)], -0.2f);
  const JointCommand back = command_from_lola(m);
  EXPECT_EQ(back.position_rad[RHipYawPitch], back.position_rad[LHipYawPitch]);
  EXPECT_EQ(back.position_rad[RHipYawPitch], -0.2f);
}

TEST(LolaConvert, AccelerometerSignIsFlippedToReadPlusGravityUpright) {
  LolaSensorMessage m;
  m.accelerometer_raw_mps2 = {0.5f, -0.25f, -9.75f};  // about -9.8 on z upright, as LoLA sends
  const SensorFrame f = sensor_frame_from_lola(m, 0.0);
  EXPECT_EQ(f.accelerometer_mps2[0], -0.5);
  EXPECT_EQ(f.accelerometer_mps2[1], 0.25);
  EXPECT_EQ(f.accelerometer_mps2[2], 9.75);
  const LolaSensorMessage back = lola_sensor_from_frame(f, {}, LolaRobotConfig{});
  EXPECT_EQ(back.accelerometer_raw_mps2, m.accelerometer_raw_mps2);
}

TEST(LolaConvert, SensorsKeepOrderAndUnits) {
  const LolaSensorMessage m = testing::distinct_sensor_message();
  const SensorFrame f = sensor_frame_from_lola(m, 1.5);
  EXPECT_EQ(f.time_s, 1.5);
  EXPECT_EQ(f.status, FrameStatus::kOk);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(f.fsr_kg[i], m.fsr_kg[i]) << i;
  EXPECT_EQ(f.fsr_kg[RFsrFL], m.fsr_kg[4]);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(f.gyroscope_radps[i], m.gyroscope_radps[i]);
  EXPECT_EQ(f.torso_angle_rad[0], m.angles_rad[0]);
  EXPECT_EQ(f.torso_angle_rad[1], m.angles_rad[1]);
  EXPECT_EQ(f.battery_charge, m.battery[0]);

  const LolaSensorMessage back =
      lola_sensor_from_frame(f, joints_from_lola(m.stiffness), m.robot_config);
  EXPECT_EQ(back.position_rad, m.position_rad);
  EXPECT_EQ(back.stiffness, m.stiffness);
  EXPECT_EQ(back.fsr_kg, m.fsr_kg);
  EXPECT_EQ(back.battery[0], m.battery[0]);
  EXPECT_EQ(encode_lola_sensor_message(back).size(), kLolaSensorMessageBytes);
}

TEST(LolaLeds, EyesShowTheControllerStateAndEarsTheBattery) {
  const auto eye = [](const LolaLeds& l, int colour) {
    return l.l_eye[static_cast<std::size_t>(colour) * 8 + 3];
  };
  const LolaLeds walking = lola_leds(LolaLedState::kWalking, 1.0);
  EXPECT_EQ(eye(walking, 0), 0.0f);
  EXPECT_EQ(eye(walking, 1), 1.0f);
  EXPECT_EQ(walking.r_eye, walking.l_eye);
  const LolaLeds safe = lola_leds(LolaLedState::kSafe, 1.0);
  EXPECT_EQ(eye(safe, 0), 1.0f);
  EXPECT_EQ(eye(safe, 1), 0.0f);
  EXPECT_EQ(safe.chest, (std::array<float, 3>{1.0f, 0.0f, 0.0f}));
  const LolaLeds idle = lola_leds(LolaLedState::kIdle, 1.0);
  EXPECT_EQ(eye(idle, 2), 1.0f);

  const auto lit = [](const LolaLeds& l) {
    int n = 0;
    for (float v : l.l_ear) n += v > 0.5f;
    return n;
  };
  EXPECT_EQ(lit(lola_leds(LolaLedState::kWalking, 1.0)), 10);
  EXPECT_EQ(lit(lola_leds(LolaLedState::kWalking, 0.45)), 5);
  EXPECT_EQ(lit(lola_leds(LolaLedState::kWalking, 0.0)), 0);
  EXPECT_EQ(lit(lola_leds(LolaLedState::kWalking, std::nan(""))), 0);
}

}  // namespace
}  // namespace gaitcoach
