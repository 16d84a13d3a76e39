// LolaWireRobot: an in-process robot seen exactly as over LoLA's socket, so that `gaitcoach run
// --robot sim` and `gaitcoach run --robot lola:S` against `sim-robot --lockstep` agree bit for
// bit.
#include "controller/runtime/lola_wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <thread>
#include <vector>

#include "robot/lola_client.hpp"
#include "robot/lola_server.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// A robot whose readings depend on what it was told, with values no float32 holds exactly and a
// clock that accumulates its period (as the simulation's does).
class EchoRobot : public RobotInterface {
 public:
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = time_s_;
    time_s_ += cycle_s();
    const double n = static_cast<double>(reads_++);
    for (const JointInfo& info : joint_table()) {
      f.joint_position_rad[info.joint] =
          0.9 * last_[info.joint] + 0.01 * std::sin(0.37 * n + static_cast<double>(info.joint));
    }
    f.accelerometer_mps2 = {0.3 + 0.01 * n, -0.2, 9.81};
    f.gyroscope_radps = {0.011, -0.023 * n, 0.0071};
    f.torso_angle_rad = {0.0123, -0.0456};
    for (std::size_t i = 0; i < f.fsr_kg.size(); ++i)
      f.fsr_kg[i] = 0.1 * static_cast<double>(i) + 0.013;
    f.battery_charge = 0.77;
    return f;
  }
  void write(const JointCommand& command) override {
    last_ = command.position_rad;
    written.push_back(command);
  }
  double cycle_s() const override { return kLolaCycleS; }

  std::vector<JointCommand> written;

 private:
  JointArray<double> last_{};
  double time_s_ = 0.0;
  long reads_ = 0;
};

// What a controller might answer: the measured posture moved a little, at a stiffness that
// depends on the frame.
JointCommand answer(const SensorFrame& f, int n) {
  JointCommand c;
  for (int j = 0; j < kJointCount; ++j) {
    c.position_rad[j] = f.joint_position_rad[j] + 0.003 * std::cos(0.1 * n + j);
  }
  c.stiffness.fill(std::min(1.0, 0.0137 * n + f.gyroscope_radps[0]));
  return c;
}

void expect_same(const SensorFrame& a, const SensorFrame& b, int n) {
  EXPECT_EQ(a.time_s, b.time_s) << n;
  EXPECT_EQ(a.status, b.status) << n;
  EXPECT_EQ(a.joint_position_rad, b.joint_position_rad) << n;
  EXPECT_EQ(a.accelerometer_mps2, b.accelerometer_mps2) << n;
  EXPECT_EQ(a.gyroscope_radps, b.gyroscope_radps) << n;
  EXPECT_EQ(a.torso_angle_rad, b.torso_angle_rad) << n;
  EXPECT_EQ(a.fsr_kg, b.fsr_kg) << n;
  EXPECT_EQ(a.battery_charge, b.battery_charge) << n;
}

TEST(LolaWireRobot, IsBitIdenticalToTheSameRobotOverTheSocketInLockstep) {
  constexpr int kCycles = 60;
  const auto path = testing::temp_dir("lola-wire-socket") / "robocup";
  EchoRobot served;
  LolaServerOptions server_options;
  server_options.socket_path = path;
  server_options.lockstep = true;
  LolaServer server(served, server_options);
  std::thread serving([&server] { server.serve(); });

  std::vector<SensorFrame> over_socket;
  {
    LolaClientOptions client_options;
    client_options.socket_path = path;
    client_options.read_timeout_s = 10.0;  // lockstep: slow is not lost
    LolaClient client(client_options);
    for (int n = 0; n < kCycles; ++n) {
      over_socket.push_back(client.read());
      client.write(answer(over_socket.back(), n));
    }
  }  // the client leaves; the server returns
  serving.join();

  EchoRobot local;
  LolaWireRobot wire(local);
  EXPECT_EQ(wire.cycle_s(), kLolaCycleS);
  for (int n = 0; n < kCycles; ++n) {
    const SensorFrame f = wire.read();
    expect_same(f, over_socket[static_cast<std::size_t>(n)], n);
    wire.write(answer(f, n));
  }
  ASSERT_EQ(local.written.size(), served.written.size());
  for (std::size_t n = 0; n < local.written.size(); ++n) {
    EXPECT_EQ(local.written[n].position_rad, served.written[n].position_rad) << n;
    EXPECT_EQ(local.written[n].stiffness, served.written[n].stiffness) << n;
  }
}

TEST(LolaWireRobot, QuantisesToFloat32KeepsOurSignsAndCouplesTheHipYawPitch) {
  EchoRobot local;
  LolaWireRobot wire(local);
  const SensorFrame first = wire.read();
  EXPECT_EQ(first.time_s, 0.0);
  EXPECT_EQ(first.accelerometer_mps2[2], static_cast<double>(9.81f)) << "upright reads +g";
  EXPECT_NE(first.accelerometer_mps2[2], 9.81) << "as a float32 crossed the wire";
  EXPECT_EQ(first.joint_position_rad[RHipYawPitch], first.joint_position_rad[LHipYawPitch]);
  EXPECT_EQ(first.battery_charge, static_cast<double>(0.77f));

  JointCommand c;
  c.position_rad.fill(0.1);
  c.position_rad[RHipYawPitch] = -0.3;  // LoLA has no slot for it
  c.stiffness.fill(0.3);
  wire.write(c);
  EXPECT_EQ(local.written.back().position_rad[LKneePitch], static_cast<double>(0.1f));
  EXPECT_EQ(local.written.back().position_rad[RHipYawPitch], static_cast<double>(0.1f));
  EXPECT_EQ(local.written.back().stiffness[LKneePitch], static_cast<double>(0.3f));
  // Frames are timed by count, as the LoLA client times them.
  EXPECT_EQ(wire.read().time_s, kLolaCycleS);
  EXPECT_EQ(wire.read().time_s, 2 * kLolaCycleS);
}

class SpoiledRobot : public EchoRobot {
 public:
  SensorFrame read() override {
    SensorFrame f = EchoRobot::read();
    if (nan_) f.torso_angle_rad[1] = std::numeric_limits<double>::quiet_NaN();
    if (flat_) f.battery_charge = 0.05;
    return f;
  }
  bool nan_ = false;
  bool flat_ = false;
};

TEST(LolaWireRobot, AFrameLoLACannotCarryIsMalformedAndAFlatBatteryCritical) {
  SpoiledRobot local;
  LolaWireRobot wire(local);
  const SensorFrame good = wire.read();
  local.nan_ = true;
  const SensorFrame bad = wire.read();
  EXPECT_EQ(bad.status, FrameStatus::kMalformed);
  EXPECT_EQ(bad.torso_angle_rad, good.torso_angle_rad) << "the last good readings";
  EXPECT_EQ(bad.time_s, kLolaCycleS);
  local.nan_ = false;
  local.flat_ = true;
  EXPECT_EQ(wire.read().status, FrameStatus::kBatteryCritical);
}

}  // namespace
}  // namespace gaitcoach
