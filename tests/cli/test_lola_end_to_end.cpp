// The must-show of the real-robot path: `gaitcoach run` over LoLA's socket against `gaitcoach
// sim-robot --lockstep` walks exactly the trajectory of the same run in-process, cell for cell.
// The in-process run sees the simulation through LoLA's float32 wire format (run --wire lola,
// the default), so the two are compared for equality, not within a tolerance.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "controller/cycle/walk_cycle.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/unix_socket.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

TEST(LolaEndToEnd, RunOverTheSocketEqualsTheInProcessRunWithTheSameSeed) {
  const fs::path dir = testing::temp_dir("lola-e2e");
  const fs::path cycle = testing::write_stepping_cycle(dir / "cycle");
  const fs::path socket = dir / "sim.sock";
  const fs::path over_socket = dir / "A.csv";
  const fs::path in_process = dir / "B.csv";

  testing::RunResult server;
  std::thread serving([&] {
    server = testing::run_gaitcoach("sim-robot --lola-socket '" + socket.string() +
                                    "' --lockstep --seed 7");
  });
  const bool listening = testing::wait_for_path(socket);
  testing::RunResult client;
  if (listening) {
    // A generous read timeout: in lockstep a loaded machine is slow, not a lost robot.
    client = testing::run_gaitcoach("run --robot 'lola:" + socket.string() + "' --cycle '" +
                                    cycle.string() +
                                    "' --seconds 3 --read-timeout 30 "
                                    "--trajectory '" +
                                    over_socket.string() + "'");
    if (client.status != 0 && fs::exists(socket)) {
      // The client never connected: connect and leave, so that the server returns.
      try {
        connect_unix_socket(socket);
      } catch (...) {
      }
    }
  }
  serving.join();
  ASSERT_TRUE(listening) << server.err;
  ASSERT_EQ(client.status, 0) << client.out << client.err;
  EXPECT_EQ(server.status, 0) << server.out << server.err;
  EXPECT_NE(server.out.find("the client left"), std::string::npos) << server.out;
  EXPECT_FALSE(fs::exists(socket)) << "sim-robot removes its socket";
  EXPECT_NE(client.out.find("3.000 s elapsed"), std::string::npos) << client.out;
  EXPECT_NE(client.out.find(" 0 fallback answers"), std::string::npos)
      << "lockstep: the controller was never late\n"
      << client.out;

  const testing::RunResult local = testing::run_gaitcoach(
      "run --robot sim --control-dt 0.012 --seed 7 --cycle '" + cycle.string() +
      "' --seconds 3 --trajectory '" + in_process.string() + "'");
  ASSERT_EQ(local.status, 0) << local.out << local.err;

  const CsvTable a = read_csv(over_socket);
  const CsvTable b = read_csv(in_process);
  ASSERT_EQ(a.columns, b.columns);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      ASSERT_EQ(a.rows[r][c], b.rows[r][c]) << "row " << r << ", " << a.columns[c];
    }
  }
  EXPECT_EQ(testing::read_file(over_socket), testing::read_file(in_process));

  // It is a walk, not a robot standing still: 3 s at 12 ms, then the ramp-down, the legs moving.
  const std::size_t time = a.column("time_s");
  const std::size_t stiffness = a.column("stiffness_max");
  const std::size_t knee = a.column("cmd_LKneePitch_rad");
  EXPECT_GE(a.rows.size(), static_cast<std::size_t>(3.0 / 0.012 + 1.0 / 0.012));
  EXPECT_DOUBLE_EQ(a.rows[1][time] - a.rows[0][time], 0.012);
  EXPECT_EQ(a.rows.front()[stiffness], 0.0) << "stiffness ramps up from 0";
  EXPECT_EQ(a.rows.back()[stiffness], 0.0) << "and down to 0";
  double knee_min = 10, knee_max = -10;
  for (const auto& row : a.rows) {
    knee_min = std::min(knee_min, row[knee]);
    knee_max = std::max(knee_max, row[knee]);
  }
  EXPECT_GT(knee_max - knee_min, 0.05);
}

}  // namespace
}  // namespace gaitcoach
