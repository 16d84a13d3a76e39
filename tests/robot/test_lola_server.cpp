#include <gtest/gtest.h>
#include <poll.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "robot/error.hpp"
#include "robot/lola_client.hpp"
#include "robot/lola_convert.hpp"
#include "robot/lola_server.hpp"
#include "tests/robot/lola_test_messages.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// A robot whose every reading is a function of its cycle count and the last command, so that a
// value lost, reordered or stale shows.
class FakeRobot : public RobotInterface {
 public:
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = 0.02 * static_cast<double>(reads_);
    for (int j = 0; j < kJointCount; ++j) {
      f.joint_position_rad[static_cast<std::size_t>(j)] =
          0.001 * static_cast<double>(reads_) + 0.01 * j + last_position_;
    }
    f.joint_position_rad[RHipYawPitch] = f.joint_position_rad[LHipYawPitch];
    f.accelerometer_mps2 = {0.1, -0.2, 9.81};
    f.gyroscope_radps = {0.01 * static_cast<double>(reads_), 0.0, -0.03};
    f.torso_angle_rad = {0.02, -0.01};
    for (std::size_t i = 0; i < f.fsr_kg.size(); ++i) f.fsr_kg[i] = 0.3 + 0.01 * i;
    f.battery_charge = 0.9;
    ++reads_;
    return f;
  }
  void write(const JointCommand& command) override {
    commands.push_back(command);
    last_position_ = command.position_rad[HeadYaw];
  }
  double cycle_s() const override { return 0.02; }

  std::vector<JointCommand> commands;

 private:
  int reads_ = 0;
  double last_position_ = 0.0;
};

// The controller side of the end-to-end test: a command computed from each frame.
JointCommand command_for(const SensorFrame& f, int cycle) {
  JointCommand c;
  for (int j = 0; j < kJointCount; ++j) {
    c.position_rad[static_cast<std::size_t>(j)] =
        f.joint_position_rad[static_cast<std::size_t>(j)] * 0.5 + 0.1 * cycle;
    c.stiffness[static_cast<std::size_t>(j)] = 0.5 + 0.01 * j;
  }
  return c;
}

struct LockstepRun {
  std::vector<SensorFrame> frames;    // what the client read
  std::vector<JointCommand> sent;     // what the controller wrote
  std::vector<JointCommand> arrived;  // what the robot got
  LolaServeSummary summary;
};

LockstepRun run_lockstep(const std::string& name, int cycles) {
  const auto path = testing::temp_dir(name) / "robocup";
  FakeRobot robot;
  LolaServerOptions server_options;
  server_options.socket_path = path;
  server_options.lockstep = true;
  LolaServer server(robot, server_options);
  LockstepRun run;
  std::thread serving([&] { run.summary = server.serve(); });
  {
    LolaClientOptions options;
    options.socket_path = path;
    options.read_timeout_s = 2.0;  // a watchdog only: lockstep never makes the client wait long
    LolaClient client(options);
    for (int i = 0; i < cycles; ++i) {
      run.frames.push_back(client.read());
      run.sent.push_back(command_for(run.frames.back(), i));
      client.write(run.sent.back());
    }
  }
  serving.join();
  run.arrived = robot.commands;
  return run;
}

double as_float(double v) {
  return static_cast<double>(static_cast<float>(v));
}

TEST(LolaServer, LockstepEndToEndDeliversEveryCommandInOrder) {
  constexpr int kCycles = 40;
  const LockstepRun run = run_lockstep("lola-server-e2e", kCycles);
  EXPECT_EQ(run.summary.end, LolaServeEnd::kClientLeft);
  EXPECT_EQ(run.summary.answers, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(run.summary.repeated_commands, 0u);
  ASSERT_EQ(run.arrived.size(), static_cast<std::size_t>(kCycles));

  FakeRobot reference;  // what the robot's readings must have been, given the commands
  for (int i = 0; i < kCycles; ++i) {
    const SensorFrame expected = reference.read();
    const SensorFrame& got = run.frames[static_cast<std::size_t>(i)];
    ASSERT_EQ(got.status, FrameStatus::kOk) << "cycle " << i;
    EXPECT_EQ(got.time_s, 0.012 * i);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_EQ(got.joint_position_rad[static_cast<std::size_t>(j)],
                as_float(expected.joint_position_rad[static_cast<std::size_t>(j)]))
          << "cycle " << i << " joint " << joint_name(static_cast<Joint>(j));
    }
    EXPECT_EQ(got.accelerometer_mps2[2], as_float(9.81));
    EXPECT_EQ(got.gyroscope_radps[0], as_float(expected.gyroscope_radps[0]));
    EXPECT_EQ(got.fsr_kg[7], as_float(expected.fsr_kg[7]));

    const JointCommand& sent = run.sent[static_cast<std::size_t>(i)];
    const JointCommand& arrived = run.arrived[static_cast<std::size_t>(i)];
    for (int j = 0; j < kJointCount; ++j) {
      const auto joint = static_cast<Joint>(j);
      const Joint source = joint == RHipYawPitch ? LHipYawPitch : joint;
      EXPECT_EQ(arrived.position_rad[joint], as_float(sent.position_rad[source]))
          << "cycle " << i << " joint " << joint_name(joint);
      EXPECT_EQ(arrived.stiffness[joint], as_float(sent.stiffness[source]));
    }
    reference.write(arrived);
  }
}

TEST(LolaServer, LockstepRunsAreIdentical) {
  const LockstepRun a = run_lockstep("lola-server-det-a", 25);
  const LockstepRun b = run_lockstep("lola-server-det-b", 25);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].joint_position_rad, b.frames[i].joint_position_rad);
    EXPECT_EQ(a.frames[i].accelerometer_mps2, b.frames[i].accelerometer_mps2);
    EXPECT_EQ(a.frames[i].time_s, b.frames[i].time_s);
  }
  ASSERT_EQ(a.arrived.size(), b.arrived.size());
  for (std::size_t i = 0; i < a.arrived.size(); ++i) {
    EXPECT_EQ(a.arrived[i].position_rad, b.arrived[i].position_rad);
    EXPECT_EQ(a.arrived[i].stiffness, b.arrived[i].stiffness);
  }
}

// A client written by hand, to misbehave on purpose.
UniqueFd connect_raw(const std::filesystem::path& path) {
  return connect_unix_socket(path);
}

std::vector<std::uint8_t> receive_exactly(int fd, std::size_t n) {
  std::vector<std::uint8_t> out;
  while (out.size() < n) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) {
      ADD_FAILURE() << "no data";
      return out;
    }
    std::vector<std::uint8_t> chunk(n - out.size());
    std::size_t got = 0;
    if (receive_some(fd, chunk, &got) == IoResult::kClosed && got == 0) break;
    out.insert(out.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got));
  }
  return out;
}

void send_all(int fd, std::span<const std::uint8_t> bytes) {
  std::size_t sent = 0;
  ASSERT_EQ(send_some(fd, bytes, &sent), IoResult::kDone);
}

TEST(LolaServer, ABadAnswerRepeatsTheLastCommandAndTheRobotMovesOn) {
  const auto path = testing::temp_dir("lola-server-bad") / "robocup";
  FakeRobot robot;
  LolaServerOptions options;
  options.socket_path = path;
  options.lockstep = true;
  options.hold_stiffness = 0.7;
  std::vector<std::string> log;
  options.log = [&](const std::string& line) { log.push_back(line); };
  LolaServer server(robot, options);
  LolaServeSummary summary;
  std::thread serving([&] { summary = server.serve(3); });
  {
    UniqueFd fd = connect_raw(path);
    const auto first = receive_exactly(fd.get(), kLolaSensorMessageBytes);
    const auto decoded = decode_lola_sensor_message(first);
    ASSERT_TRUE(decoded.ok()) << decoded.error.message;
    EXPECT_EQ(decoded.message->robot_config, LolaRobotConfig{});
    EXPECT_EQ(decoded.message->stiffness[0], 0.7f);  // the hold command's, until answered
    // A NaN answer: counted, reported, and the robot holds.
    auto entries = testing::actuator_entries();
    testing::set_entry(entries, "Position", testing::floats(25, std::nanf("")));
    send_all(fd.get(), testing::pack_map(entries));
    receive_exactly(fd.get(), kLolaSensorMessageBytes);
    // A good one.
    LolaActuatorMessage good;
    good.position_rad.fill(0.25f);
    good.stiffness.fill(1.0f);
    send_all(fd.get(), encode_lola_actuator_message(good));
    receive_exactly(fd.get(), kLolaSensorMessageBytes);
    send_all(fd.get(), encode_lola_actuator_message(good));
    serving.join();
  }
  EXPECT_EQ(summary.end, LolaServeEnd::kCycleLimit);
  EXPECT_EQ(summary.cycles, 3u);
  EXPECT_EQ(summary.malformed_answers, 1u);
  EXPECT_EQ(summary.repeated_commands, 1u);
  ASSERT_EQ(robot.commands.size(), 3u);
  EXPECT_EQ(robot.commands[0].stiffness[HeadYaw], 0.7);
  EXPECT_EQ(robot.commands[0].position_rad[LKneePitch], 0.01 * static_cast<int>(LKneePitch));
  EXPECT_EQ(robot.commands[1].position_rad[LKneePitch], 0.25);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("\"Position\""), std::string::npos) << log[0];
}

TEST(LolaServer, RealTimeRepeatsTheLastCommandForASilentClient) {
  const auto path = testing::temp_dir("lola-server-rt") / "robocup";
  FakeRobot robot;
  LolaServerOptions options;
  options.socket_path = path;
  options.lockstep = false;
  LolaServer server(robot, options);
  LolaServeSummary summary;
  std::thread serving([&] { summary = server.serve(4); });
  UniqueFd fd = connect_raw(path);  // connects and never answers
  serving.join();
  EXPECT_EQ(summary.end, LolaServeEnd::kCycleLimit);
  EXPECT_EQ(summary.cycles, 4u);
  EXPECT_EQ(summary.answers, 0u);
  EXPECT_EQ(summary.repeated_commands, 4u);
  ASSERT_EQ(robot.commands.size(), 4u);
  for (const auto& c : robot.commands) {
    EXPECT_EQ(c.position_rad, robot.commands[0].position_rad);
    EXPECT_EQ(c.stiffness[HeadYaw], 1.0);
  }
}

TEST(LolaServer, StopEndsServingAndTheSocketFileIsRemoved) {
  const auto path = testing::temp_dir("lola-server-stop") / "robocup";
  FakeRobot robot;
  LolaServeSummary summary;
  {
    LolaServerOptions options;
    options.socket_path = path;
    LolaServer server(robot, options);
    EXPECT_TRUE(std::filesystem::exists(path));
    std::thread serving([&] { summary = server.serve(); });
    server.stop();
    serving.join();
  }
  EXPECT_EQ(summary.end, LolaServeEnd::kStopped);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(robot.commands.empty());
}

TEST(LolaServer, StaleSocketIsReplacedButOtherFilesAreNot) {
  const auto dir = testing::temp_dir("lola-server-paths");
  FakeRobot robot;
  LolaServerOptions options;
  options.socket_path = dir / "robocup";
  { UniqueFd stale = listen_unix_socket(options.socket_path); }  // closed, file left behind
  EXPECT_NO_THROW(LolaServer server(robot, options));

  options.socket_path = dir / "notes.txt";
  std::ofstream(options.socket_path) << "keep me";
  EXPECT_THROW(LolaServer server(robot, options), InputError);
  EXPECT_EQ(testing::read_file(options.socket_path), "keep me");

  options.socket_path = dir / "robocup2";
  options.robot_config.body_id = "TOO-SHORT";
  EXPECT_THROW(LolaServer server(robot, options), InputError);
}

}  // namespace
}  // namespace gaitcoach
