// A person at the handles, without a Wiimote: a recorded hand-event stream replayed through the
// same teacher as the device's, on the simulated Nao; and the commands' answers when no
// Wiimote is there.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "robot/unix_socket.hpp"
#include "teacher_bot/hand_events.hpp"
#include "teacher_bot/wiimote_device.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

// Four seconds of a person: the neutral pose taken at 0.2 s, B held from 0.5 s with the Wiimote
// rolling gently and the Nunchuk tilted forward, A at 2.5 s (a new run), Home at 4 s.
fs::path write_hands(const fs::path& path) {
  std::ofstream out(path);
  out << kHandEventsHeader << "\n# a test person\n";
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    std::uint32_t b = 0;
    if (k == 20) b |= hand_button::kOne;
    if (k >= 50) b |= hand_button::kB;
    if (k == 250) b |= hand_button::kA;
    if (k == 400) b |= hand_button::kHome;
    const double roll = k >= 50 ? 0.2 * std::sin(2.0 * t) : 0.0;
    const double pitch = k >= 50 ? 0.1 : 0.0;
    HandEvent w{t, Handle::kWiimote, {-std::sin(roll), 0.0, std::cos(roll)}, b};
    HandEvent n{t + 0.005, Handle::kNunchuk, {0.0, -std::sin(pitch), std::cos(pitch)}, 0};
    out << format_hand_event(w) << "\n" << format_hand_event(n) << "\n";
  }
  return path;
}

std::string demonstrate(const fs::path& cycle, const fs::path& hands, const fs::path& out,
                        const std::string& more = "") {
  return "demonstrate --cycle '" + cycle.string() + "' --teacher 'replay:" + hands.string() +
         "' --minutes 1 --seed 5 --out '" + out.string() + "' " + more;
}

TEST(CliPersonDemonstrate, AReplayedSessionGivesTheSameDemonstrationDirectoryTwice) {
  const fs::path dir = testing::temp_dir("cli-person-replay");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const fs::path hands = write_hands(dir / "hands.txt");
  const auto a = testing::run_gaitcoach(demonstrate(cycle, hands, dir / "A"));
  ASSERT_EQ(a.status, 0) << a.out << a.err;
  const auto b = testing::run_gaitcoach(demonstrate(cycle, hands, dir / "B"));
  ASSERT_EQ(b.status, 0) << b.out << b.err;
  for (const char* file : {"demonstrations.csv", "demo.json"}) {
    EXPECT_EQ(testing::read_file(dir / "A" / file), testing::read_file(dir / "B" / file)) << file;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "A"), fs::directory_iterator{}), 2);

  const DemoDirectory demo = load_demo_directory(dir / "A");
  EXPECT_EQ(demo.info["teacher"], "replay");
  EXPECT_EQ(demo.info["teacher_hands"], hands.string());
  EXPECT_EQ(demo.info["pace"], "none");
  EXPECT_EQ(demo.info["robot"], "sim");
  EXPECT_EQ(demo.info["teacher_parameters"]["gamma_mm_per_rad"], 50.0);
  // A ended the first run at 2.5 s, Home the session at 4 s (the session clock goes on across
  // runs, so the second run is about 1.5 s long).
  const auto& runs = demo.info["run_log"];
  ASSERT_EQ(runs.size(), 2u) << demo.info.dump(1);
  EXPECT_TRUE(runs[0]["ended_by_teacher"].get<bool>());
  EXPECT_NEAR(runs[0]["duration_s"].get<double>(), 2.5, 0.03);
  EXPECT_TRUE(runs[1]["ended_by_teacher"].get<bool>());
  EXPECT_NEAR(runs[1]["duration_s"].get<double>(), 1.5, 0.05);
  // The Nunchuk tilted forward 0.1 rad with B held: the left foot 5 mm forward, once the rate
  // limit has brought it in; the Wiimote's roll moves the right foot sideways.
  const auto& points = demo.demonstrations.points;
  ASSERT_FALSE(points.empty());
  double max_left_x = 0.0, max_right_y = 0.0;
  for (const auto& p : points) {
    max_left_x = std::max(max_left_x, p.correction.left_x_mm);
    max_right_y = std::max(max_right_y, std::abs(p.correction.right_y_mm));
    EXPECT_EQ(p.correction.left_y_mm, 0.0);
  }
  EXPECT_NEAR(max_left_x, 5.0, 1e-6);
  EXPECT_GT(max_right_y, 5.0);
  EXPECT_NE(a.out.find("2 runs, 0 falls"), std::string::npos) << a.out;
}

TEST(CliPersonDemonstrate, TheJointsInterfaceRecordsHipOffsets) {
  const fs::path dir = testing::temp_dir("cli-person-joints");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const fs::path hands = write_hands(dir / "hands.txt");
  const auto r = testing::run_gaitcoach(demonstrate(cycle, hands, dir / "J", "--interface joints"));
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const DemoDirectory demo = load_demo_directory(dir / "J");
  ASSERT_FALSE(demo.joint_demonstrations.empty());
  double min_left_pitch = 0.0;
  for (const auto& p : demo.joint_demonstrations) {
    min_left_pitch = std::min(min_left_pitch, p.correction.left_pitch_rad);
  }
  // The Nunchuk forward 0.1 rad bends the left half forward: a hip pitch of -0.2 x 0.1.
  EXPECT_NEAR(min_left_pitch, -0.02, 1e-9);
}

TEST(CliPersonDemonstrate, ABadHandFileOrFlagIsOneLineAndWritesNothing) {
  const fs::path dir = testing::temp_dir("cli-person-bad");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  {
    std::ofstream out(dir / "bad.txt");
    out << kHandEventsHeader << "\n0 wiimote 0 0 1 -\n0.1 wiimote 0 zero 1 -\n";
  }
  auto r = testing::run_gaitcoach(demonstrate(cycle, dir / "bad.txt", dir / "out"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find((dir / "bad.txt").string() + ":3: field ay_g: expected a finite number"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));

  r = testing::run_gaitcoach(demonstrate(cycle, dir / "bad.txt", dir / "out", "--hand-noise 0"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--hand-noise is the synthetic teacher's"), std::string::npos) << r.err;
  r = testing::run_gaitcoach("demonstrate --cycle '" + cycle.string() +
                             "' --teacher bot --robot lola --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("teaches only --robot sim"), std::string::npos) << r.err;
  r = testing::run_gaitcoach("demonstrate --cycle '" + cycle.string() +
                             "' --teacher wimote --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--teacher expects bot, wiimote, wiimote:DEVICE or replay:FILE"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliPersonDemonstrate, WithoutAWiimoteBothCommandsSayWhatWasLookedFor) {
  if (!list_wiimotes().empty()) GTEST_SKIP() << "a Wiimote is connected";
  const fs::path dir = testing::temp_dir("cli-person-nodevice");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  auto r = testing::run_gaitcoach("demonstrate --cycle '" + cycle.string() +
                                  "' --teacher wiimote --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no Wiimote found: xwii_monitor lists no HID device bound to the "
                       "hid-wiimote driver"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));

  r = testing::run_gaitcoach("record-hands --out '" + (dir / "hands.txt").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no Wiimote found"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1)
      << "only the cycle directory";
}

}  // namespace
}  // namespace gaitcoach

namespace gaitcoach {
namespace {

// The real-robot path without a robot: a person (replayed) teaches over LoLA's socket, against
// gaitcoach sim-robot in lockstep. A at 0.3 s starts a run (on the wall clock, as the robot
// rests), A at 2.5 s of the session ends it, Home at 3 s ends the session.
TEST(CliPersonDemonstrate, OverLolaEachRunGoesThroughTheSafetyLayer) {
  const fs::path dir = testing::temp_dir("cli-person-lola");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const fs::path socket = dir / "sim.sock";
  {
    std::ofstream out(dir / "hands.txt");
    out << kHandEventsHeader << "\n";
    for (int k = 0; k <= 300; ++k) {
      const double t = 0.01 * k;
      std::uint32_t b = k >= 40 ? hand_button::kB : 0;
      if (k == 10) b |= hand_button::kOne;
      if (k == 30 || k == 250) b |= hand_button::kA;
      if (k == 300) b |= hand_button::kHome;
      const double pitch = k >= 40 ? 0.1 : 0.0;
      out << format_hand_event({t, Handle::kWiimote, {0, -std::sin(pitch), std::cos(pitch)}, b})
          << "\n"
          << format_hand_event({t, Handle::kNunchuk, {0, 0, 1}, 0}) << "\n";
    }
  }
  testing::RunResult server;
  std::thread serving([&] {
    server = testing::run_gaitcoach("sim-robot --lola-socket '" + socket.string() +
                                    "' --lockstep --seed 3");
  });
  const bool listening = testing::wait_for_path(socket);
  testing::RunResult client;
  if (listening) {
    client = testing::run_gaitcoach("demonstrate --robot 'lola:" + socket.string() + "' --cycle '" +
                                    cycle.string() +
                                    "' --teacher 'replay:" + (dir / "hands.txt").string() +
                                    "' --read-timeout 30 --out '" + (dir / "demo").string() + "'");
    if (client.status != 0 && fs::exists(socket)) {
      try {
        connect_unix_socket(socket);
      } catch (...) {
      }
    }
  }
  serving.join();
  ASSERT_TRUE(listening) << server.err;
  ASSERT_EQ(client.status, 0) << client.out << client.err;
  EXPECT_NE(client.out.find("run: stopped: stop requested after"), std::string::npos) << client.out;
  EXPECT_NE(client.out.find("stiffness ramped down to 0"), std::string::npos) << client.out;
  const DemoDirectory demo = load_demo_directory(dir / "demo");
  EXPECT_EQ(demo.info["robot"], "lola:" + socket.string());
  EXPECT_EQ(demo.info["control_dt_s"], 0.012);
  const auto& runs = demo.info["run_log"];
  ASSERT_EQ(runs.size(), 1u) << demo.info.dump(1);
  EXPECT_TRUE(runs[0]["ended_by_teacher"].get<bool>());
  EXPECT_TRUE(runs[0]["distance_m"].is_null());
  // From A at 0.3 s to A at 2.5 s of the session clock, less the wall-clock moments the replay
  // was read at while the robot rested.
  EXPECT_NEAR(runs[0]["duration_s"].get<double>(), 2.2, 0.1);
  ASSERT_FALSE(demo.demonstrations.points.empty());
  double max_right_x = 0.0;
  for (const auto& p : demo.demonstrations.points) {
    max_right_x = std::max(max_right_x, p.correction.right_x_mm);
  }
  EXPECT_NEAR(max_right_x, 5.0, 0.05);  // the Wiimote 0.1 rad forward
}

}  // namespace
}  // namespace gaitcoach

namespace gaitcoach {
namespace {

// The synthetic teacher stays as it was: its demo.json has none of a person's entries, and the
// wall clock only slows the same session down.
TEST(CliPersonDemonstrate, TheSyntheticTeachersRecordingIsTheSameAtWallClockTime) {
  const fs::path dir = testing::temp_dir("cli-person-bot-pace");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const std::string common = "demonstrate --cycle '" + cycle.string() +
                             "' --minutes 0.05 --sessions 1 --seed 3 --watch 0 --out '";
  const auto fast = testing::run_gaitcoach(common + (dir / "fast").string() + "'");
  ASSERT_EQ(fast.status, 0) << fast.err;
  const auto wall = testing::run_gaitcoach(common + (dir / "wall").string() + "' --pace wall");
  ASSERT_EQ(wall.status, 0) << wall.err;
  for (const char* file : {"demonstrations.csv", "demo.json"}) {
    EXPECT_EQ(testing::read_file(dir / "fast" / file), testing::read_file(dir / "wall" / file))
        << file;
  }
  const DemoDirectory demo = load_demo_directory(dir / "fast");
  for (const char* key : {"robot", "pace", "teacher_hands"}) {
    EXPECT_FALSE(demo.info.contains(key)) << key;
  }
  for (const auto& run : demo.info["run_log"]) EXPECT_FALSE(run.contains("ended_by_teacher"));
}

}  // namespace
}  // namespace gaitcoach
