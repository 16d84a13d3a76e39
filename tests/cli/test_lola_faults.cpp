// The real-robot client under faults (issue 20, item 6): `gaitcoach run --robot lola:PATH` as a
// subprocess against a robot end of the socket that misbehaves on purpose (late, torn, reordered,
// duplicated or mis-sized messages, a stalled socket), and against `gaitcoach sim-robot` killed
// mid-walk. Every case: the client is in its safe state in the cycle it sees the fault (every
// command from then on at the safe stiffness, eyes red), says why on its last lines, exits 3, and
// no command it ever sent, on the wire or in its trajectory, is outside the joint limits or moves
// a joint faster than its velocity limit.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/lola_convert.hpp"
#include "robot/lola_leds.hpp"
#include "robot/lola_protocol.hpp"
#include "robot/unix_socket.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The client's --read-timeout: long enough that a loaded machine is not taken for a lost robot.
constexpr double kReadTimeoutS = 0.25;
constexpr double kSafeStiffness = 0.1;  // SafetyConfig::safe_stiffness
constexpr int kRampUpCycles = 84;       // 1 s at 12 ms
constexpr int kWalkCycles = 20;         // after the ramp-up, before the fault
constexpr double kCharge = 0.5;

LolaSensorMessage upright_message() {
  SensorFrame f;
  f.joint_position_rad = testing::stepping_cycle().at(0);
  f.accelerometer_mps2 = {0.0, 0.0, 9.81};
  f.battery_charge = kCharge;
  JointArray<double> stiffness{};
  return lola_sensor_from_frame(f, stiffness, LolaRobotConfig{});
}

float max_of(const LolaJointArray<float>& a) {
  float m = 0.0f;
  for (float v : a) m = std::max(m, v);
  return m;
}

// Every command inside the joint limits, and each cycle's change within the velocity limit of a
// cycle (positions in the joint table's order).
void expect_within_limits(const JointArray<double>& q,
                          const std::optional<JointArray<double>>& before, double cycle_s,
                          const std::string& where) {
  for (const JointInfo& info : joint_table()) {
    const double v = q[info.joint];
    EXPECT_GE(v, info.lower_rad - 1e-5) << where << ": " << info.name;
    EXPECT_LE(v, info.upper_rad + 1e-5) << where << ": " << info.name;
    if (before) {
      EXPECT_LE(std::abs(v - (*before)[info.joint]), info.urdf_velocity_radps * cycle_s + 1e-5)
          << where << ": " << info.name << " moved faster than its velocity limit";
    }
  }
}

// The robot's end of the socket, misbehaving on request; every answer is checked against the
// limits. Waits have a watchdog so that a bug fails the test instead of hanging it.
class FaultyRobot {
 public:
  explicit FaultyRobot(const fs::path& path) : listen_(listen_unix_socket(path)) {}

  bool accept() {
    pollfd p{listen_.get(), POLLIN, 0};
    if (::poll(&p, 1, kWatchdogMs) <= 0) return false;
    conn_ = accept_unix_socket(listen_.get());
    return conn_.valid();
  }

  // False once the client has closed its end.
  bool send(std::span<const std::uint8_t> bytes) {
    while (!bytes.empty()) {
      std::size_t sent = 0;
      const IoResult r = send_some(conn_.get(), bytes, &sent);
      bytes = bytes.subspan(sent);
      if (r == IoResult::kClosed) return false;
      if (r == IoResult::kWouldBlock) {
        pollfd p{conn_.get(), POLLOUT, 0};
        if (::poll(&p, 1, kWatchdogMs) <= 0) return false;
      }
    }
    return true;
  }
  bool send(const LolaSensorMessage& m) { return send(encode_lola_sensor_message(m)); }

  // The next answer, checked against the limits; nullopt once the client has gone (or, a
  // failure, after the watchdog).
  std::optional<LolaActuatorMessage> answer() {
    for (;;) {
      if (auto d = stream_.next()) {
        EXPECT_TRUE(d->ok()) << d->error.message;
        if (!d->ok()) continue;
        const JointArray<double> q = joints_from_lola(d->message->position_rad);
        expect_within_limits(q, last_, kLolaCycleS, "answer " + std::to_string(answers_));
        last_ = q;
        ++answers_;
        return d->message;
      }
      pollfd p{conn_.get(), POLLIN, 0};
      if (::poll(&p, 1, kWatchdogMs) <= 0) {
        ADD_FAILURE() << "no answer from the client within the watchdog";
        return std::nullopt;
      }
      std::array<std::uint8_t, 4096> chunk{};
      std::size_t n = 0;
      const IoResult r = receive_some(conn_.get(), chunk, &n);
      stream_.append(std::span(chunk).first(n));
      if (r == IoResult::kClosed && n == 0) return std::nullopt;
    }
  }

  // One cycle: a message, its answer.
  std::optional<LolaActuatorMessage> cycle(const LolaSensorMessage& m) {
    if (!send(m)) return std::nullopt;
    return answer();
  }

  // Answers queued already (after a burst), without waiting for more.
  int drain_answers() {
    int n = 0;
    for (;;) {
      pollfd p{conn_.get(), POLLIN, 0};
      if (stream_.buffered_bytes() < kLolaActuatorMessageBytes / 2 && ::poll(&p, 1, 200) <= 0)
        return n;
      if (!answer()) return n;
      ++n;
    }
  }

  void close() { conn_.reset(); }

 private:
  static constexpr int kWatchdogMs = 20000;
  UniqueFd listen_;
  UniqueFd conn_;
  LolaActuatorStream stream_;
  std::optional<JointArray<double>> last_;
  int answers_ = 0;
};

// `gaitcoach run` on a FaultyRobot: started in the constructor, connected, walked through the
// ramp-up and kWalkCycles cycles; the test then does the fault and calls after_fault().
struct FaultRun {
  explicit FaultRun(const std::string& name)
      : dir(testing::temp_dir(name)), socket(dir / "robocup"), robot(socket) {
    cycle = testing::write_stepping_cycle(dir / "cycle");
    trajectory = dir / "trajectory.csv";
    client = std::thread([this] {
      result = testing::run_gaitcoach("run --robot 'lola:" + socket.string() + "' --cycle '" +
                                      cycle.string() + "' --seconds 0 --read-timeout " +
                                      std::to_string(kReadTimeoutS) + " --trajectory '" +
                                      trajectory.string() + "'");
    });
    connected = robot.accept();
    if (!connected) return;
    for (int n = 0; n < kRampUpCycles + kWalkCycles; ++n) {
      const auto a = robot.cycle(upright);
      if (!a) {
        ADD_FAILURE() << "the client stopped before the fault, at cycle " << n;
        return;
      }
      walked = n + 1;
    }
  }
  ~FaultRun() {
    robot.close();
    if (client.joinable()) client.join();
  }

  // Good messages from here on until the client leaves: every answer at the safe stiffness with
  // red eyes (the first one is the cycle the fault was seen in, or the next).
  void after_fault() {
    const LolaLeds red = lola_leds(LolaLedState::kSafe, kCharge);
    for (int n = 0; n < 400; ++n) {
      const auto a = robot.cycle(upright);
      if (!a) break;
      EXPECT_LE(max_of(a->stiffness), kSafeStiffness + 1e-6)
          << "answer " << n << " after the fault";
      EXPECT_EQ(a->leds, red) << "answer " << n << " after the fault";
    }
  }

  testing::RunResult finish() {
    robot.close();
    client.join();
    return result;
  }

  // The client's own record: the safe state from the cycle of the fault on, the limits kept.
  // `fault_cycle`: the row of the cycle that sees the fault, the first after the walk; `slack`
  // more when the fault's bytes hold a good message first.
  void expect_trajectory_safe_at(int fault_cycle, int slack = 0) {
    ASSERT_TRUE(fs::exists(trajectory)) << "the run writes its trajectory";
    const CsvTable t = read_csv(trajectory);
    const std::size_t state = t.column("safety_state");
    const std::size_t stiffness = t.column("stiffness_max");
    std::optional<JointArray<double>> before;
    int first_safe = -1;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      JointArray<double> q{};
      for (const JointInfo& info : joint_table())
        q[info.joint] = t.rows[r][t.column("cmd_" + std::string(info.name) + "_rad")];
      expect_within_limits(q, before, kLolaCycleS, "trajectory row " + std::to_string(r));
      before = q;
      if (first_safe < 0 && t.rows[r][state] == 3.0) first_safe = static_cast<int>(r);  // kSafe
      if (first_safe >= 0) {
        EXPECT_LE(t.rows[r][stiffness], kSafeStiffness + 1e-9) << "row " << r;
        EXPECT_NE(t.rows[r][state], 1.0) << "row " << r << ": active again after the fault";
      }
    }
    ASSERT_GE(first_safe, 0) << "the run never entered its safe state";
    EXPECT_GE(first_safe, fault_cycle) << "the safe state came before the fault";
    EXPECT_LE(first_safe, fault_cycle + slack) << "the safe state came cycles after the fault";
  }

  fs::path dir, socket, cycle, trajectory;
  FaultyRobot robot;
  LolaSensorMessage upright = upright_message();
  testing::RunResult result;
  std::thread client;
  bool connected = false;
  int walked = 0;
};

void expect_safe_exit(const testing::RunResult& r, const std::string& why) {
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("run: stopped: safe state after"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find(why), std::string::npos) << "expected '" << why << "'\n"
                                                          << r.out << r.err;
}

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

TEST(LolaFaults, AFrameLaterThanTheReadTimeoutIsALostStream) {
  FaultRun run("lola-fault-late");
  ASSERT_TRUE(run.connected);
  ASSERT_EQ(run.walked, kRampUpCycles + kWalkCycles);
  sleep_s(4 * kReadTimeoutS);  // the next frame comes four read timeouts late
  run.after_fault();
  const testing::RunResult r = run.finish();
  expect_safe_exit(r, "sensor stream lost");
  EXPECT_NE(r.err.find("no sensor message for"), std::string::npos) << r.err;
  run.expect_trajectory_safe_at(run.walked);
}

TEST(LolaFaults, AStalledSocketIsALostStreamAndTheClientDoesNotHang) {
  FaultRun run("lola-fault-stall");
  ASSERT_TRUE(run.connected);
  ASSERT_EQ(run.walked, kRampUpCycles + kWalkCycles);
  // The robot neither sends nor reads: the client must notice, ramp down and exit by itself
  // (each ramp-down cycle waits one read timeout for a frame that does not come).
  const auto start = Clock::now();
  run.client.join();
  const double waited_s = std::chrono::duration<double>(Clock::now() - start).count();
  expect_safe_exit(run.result, "sensor stream lost");
  EXPECT_LT(waited_s, 60.0) << "the client hung on a silent socket";
  run.expect_trajectory_safe_at(run.walked);
}

TEST(LolaFaults, AMessageTruncatedByASilentRobotIsALostStream) {
  FaultRun run("lola-fault-truncated");
  ASSERT_TRUE(run.connected);
  const auto bytes = encode_lola_sensor_message(run.upright);
  ASSERT_TRUE(run.robot.send(std::span(bytes).first(bytes.size() / 3)));
  sleep_s(4 * kReadTimeoutS);
  run.robot.close();
  const testing::RunResult r = run.finish();
  expect_safe_exit(r, "sensor stream lost");
  run.expect_trajectory_safe_at(run.walked);
}

TEST(LolaFaults, ATruncatedMessageFollowedByTheNextIsMalformed) {
  FaultRun run("lola-fault-torn");
  ASSERT_TRUE(run.connected);
  const auto bytes = encode_lola_sensor_message(run.upright);
  // 500 bytes of a message, then the next whole: its first 396 complete the torn one's 896.
  std::vector<std::uint8_t> torn(bytes.begin(), bytes.begin() + 500);
  torn.insert(torn.end(), bytes.begin(), bytes.end());
  ASSERT_TRUE(run.robot.send(torn));
  EXPECT_GE(run.robot.drain_answers(), 1);
  run.after_fault();
  const testing::RunResult r = run.finish();
  expect_safe_exit(r, "malformed sensor frame");
  EXPECT_NE(r.err.find("lola client:"), std::string::npos) << "the decode error is shown\n"
                                                           << r.err;
  run.expect_trajectory_safe_at(run.walked);
}

TEST(LolaFaults, AMessageOfTheWrongSizeIsMalformed) {
  // 892 and 900 bytes: four bytes cut from the middle, or four more at the end.
  for (const int change : {-4, 4}) {
    FaultRun run("lola-fault-size" + std::to_string(change));
    ASSERT_TRUE(run.connected);
    std::vector<std::uint8_t> bytes = encode_lola_sensor_message(run.upright);
    if (change < 0) {
      bytes.erase(bytes.begin() + 100, bytes.begin() + 100 - change);
    } else {
      bytes.insert(bytes.end(), static_cast<std::size_t>(change), std::uint8_t{0xc0});
    }
    ASSERT_EQ(bytes.size(), kLolaSensorMessageBytes + change);
    // With the next message in the same write: the robot's 896-byte frames now cut across both.
    const auto next = encode_lola_sensor_message(run.upright);
    bytes.insert(bytes.end(), next.begin(), next.end());
    ASSERT_TRUE(run.robot.send(bytes));
    EXPECT_GE(run.robot.drain_answers(), 1);
    run.after_fault();
    const testing::RunResult r = run.finish();
    expect_safe_exit(r, "malformed sensor frame");
    // 900 bytes: the first 896 are the whole message, the frame after it is the bad one.
    run.expect_trajectory_safe_at(run.walked, change > 0 ? 1 : 0);
  }
}

TEST(LolaFaults, AMessageWhoseHalvesArriveOutOfOrderIsMalformed) {
  FaultRun run("lola-fault-order");
  ASSERT_TRUE(run.connected);
  const auto bytes = encode_lola_sensor_message(run.upright);
  std::vector<std::uint8_t> swapped(bytes.begin() + 448, bytes.end());
  swapped.insert(swapped.end(), bytes.begin(), bytes.begin() + 448);
  swapped.insert(swapped.end(), bytes.begin(), bytes.end());  // and the next message, whole
  ASSERT_TRUE(run.robot.send(swapped));
  EXPECT_GE(run.robot.drain_answers(), 1);
  run.after_fault();
  const testing::RunResult r = run.finish();
  expect_safe_exit(r, "malformed sensor frame");
  run.expect_trajectory_safe_at(run.walked);
}

TEST(LolaFaults, ABurstOfDuplicatedMessagesIsFramesMissing) {
  FaultRun run("lola-fault-duplicates");
  ASSERT_TRUE(run.connected);
  // One message repeated twelve times in one write: the client answers each (every message gets
  // exactly one answer), and its controller, reading the newest, finds at least three frames
  // skipped, the safety layer's limit, within the few cycles its reads interleave with them.
  constexpr int kCopies = 12;
  const auto bytes = encode_lola_sensor_message(run.upright);
  std::vector<std::uint8_t> burst;
  for (int i = 0; i < kCopies; ++i) burst.insert(burst.end(), bytes.begin(), bytes.end());
  ASSERT_TRUE(run.robot.send(burst));
  EXPECT_EQ(run.robot.drain_answers(), kCopies) << "one answer per message, duplicates included";
  run.after_fault();
  const testing::RunResult r = run.finish();
  expect_safe_exit(r, "consecutive sensor frames missing");
  run.expect_trajectory_safe_at(run.walked, 3);
}

// sim-robot in a process of its own, so that the test can kill it.
pid_t spawn_sim_robot(const fs::path& socket, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string out = log.string();
    std::FILE* f = std::freopen(out.c_str(), "w", stdout);
    std::FILE* g = std::freopen((out + ".err").c_str(), "w", stderr);
    (void)f;
    (void)g;
    const std::string s = socket.string();
    ::execl(GAITCOACH_BINARY, GAITCOACH_BINARY, "sim-robot", "--lola-socket", s.c_str(), "--seed",
            "3", "--lockstep", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

TEST(LolaFaults, TheRobotProcessKilledMidWalkStopsTheRunAtOnce) {
  const fs::path dir = testing::temp_dir("lola-fault-killed");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const fs::path socket = dir / "sim.sock";
  const fs::path trajectory = dir / "trajectory.csv";
  const pid_t server = spawn_sim_robot(socket, dir / "sim-robot.log");
  ASSERT_GT(server, 0);
  for (int i = 0; i < 3000 && !fs::exists(socket); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a watchdog, not a timing
  ASSERT_TRUE(fs::exists(socket)) << testing::read_file(dir / "sim-robot.log.err");

  testing::RunResult client;
  const auto started = Clock::now();
  std::thread running([&] {
    client = testing::run_gaitcoach(
        "run --robot 'lola:" + socket.string() + "' --cycle '" + cycle.string() +
        "' --seconds 0 --read-timeout 1 --trajectory '" + trajectory.string() + "'");
  });
  // Mid-walk: the client has walked past its ramp-up. In lockstep, so that a loaded machine
  // slows the walk down instead of making the client miss frames.
  std::this_thread::sleep_for(std::chrono::milliseconds(12000));
  ASSERT_EQ(::kill(server, SIGKILL), 0);
  int status = 0;
  ::waitpid(server, &status, 0);
  const auto killed = Clock::now();
  running.join();
  const double after_kill_s = std::chrono::duration<double>(Clock::now() - killed).count();
  EXPECT_TRUE(WIFSIGNALED(status));
  (void)started;

  expect_safe_exit(client, "sensor stream lost");
  EXPECT_NE(client.err.find("the robot closed the socket"), std::string::npos) << client.err;
  // A closed socket is seen at once, not after the 1 s read timeout of each ramp-down cycle.
  EXPECT_LT(after_kill_s, 10.0);
  const CsvTable t = read_csv(trajectory);
  const std::size_t state = t.column("safety_state");
  const std::size_t stiffness = t.column("stiffness_max");
  std::optional<JointArray<double>> before;
  int first_safe = -1;
  int active = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    JointArray<double> q{};
    for (const JointInfo& info : joint_table())
      q[info.joint] = t.rows[r][t.column("cmd_" + std::string(info.name) + "_rad")];
    expect_within_limits(q, before, kLolaCycleS, "trajectory row " + std::to_string(r));
    before = q;
    if (t.rows[r][state] == 1.0) ++active;
    if (first_safe < 0 && t.rows[r][state] == 3.0) first_safe = static_cast<int>(r);
    if (first_safe >= 0) {
      EXPECT_LE(t.rows[r][stiffness], kSafeStiffness + 1e-9) << "row " << r;
    }
  }
  EXPECT_GT(active, 0) << "it was walking when the robot died";
  EXPECT_GE(first_safe, 0) << "the run never entered its safe state";
  fs::remove(socket);
}

}  // namespace
}  // namespace gaitcoach
