#include <chrono>
#include <cmath>
#include <iostream>
#include <stop_token>
#include <thread>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/runtime/safety.hpp"
#include "robot/lola_server.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

std::string_view end_text(LolaServeEnd end) {
  switch (end) {
    case LolaServeEnd::kClientLeft:
      return "the client left";
    case LolaServeEnd::kStopped:
      return "stopped by a signal";
    case LolaServeEnd::kCycleLimit:
      return "cycle limit reached";
  }
  return "unknown";
}

int run_sim_robot(const Args& args) {
  const std::string socket = args.str("lola-socket");
  const auto max_cycles = static_cast<std::uint64_t>(args.integer("cycles", 0, 1000000000L));
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  if (std::abs(config.control_dt_s - kLolaCycleS) > 1e-12) {
    std::cerr << "sim-robot: note: --control-dt " << config.control_dt_s
              << " s is not LoLA's 12 ms; a LoLA client times frames at 12 ms regardless\n";
  }
  const std::unique_ptr<SimulatedRobot> robot_ptr = make_sim_robot(model, config);
  SimulatedRobot& robot = *robot_ptr;
  if (args.choice("start", {"crouch", "stand"}) == "crouch") robot.reset_posture(crouch_posture());

  LolaServerOptions options;
  options.socket_path = socket;
  options.lockstep = args.has("lockstep");
  options.cycle_s = config.control_dt_s;
  LolaServer server(robot, options);

  std::cerr << "sim-robot: serving the Bullet Nao on " << socket << " ("
            << (options.lockstep ? "lockstep" : "real time") << ", " << config.control_dt_s * 1000.0
            << " ms cycles, seed " << config.seed << ")\n";
  // The handler only sets a flag; this thread turns it into a stop the server's poll sees, so
  // the socket file is removed on the way out instead of being left behind.
  clear_stop_signal();
  install_stop_signal_handlers();
  LolaServeSummary summary;
  {
    const std::jthread watcher([&server](std::stop_token done) {
      while (!done.stop_requested()) {
        if (stop_signal_received()) {
          server.stop();
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    summary = server.serve(max_cycles);
  }
  std::cout << "sim-robot: " << end_text(summary.end) << " after " << summary.cycles << " cycles ("
            << summary.cycles * config.control_dt_s << " s simulated): " << summary.answers
            << " answers, " << summary.repeated_commands << " repeated commands, "
            << summary.malformed_answers << " malformed answers\n";
  return 0;
}

}  // namespace

Command sim_robot_command() {
  Command c;
  c.name = "sim-robot";
  c.summary = "serve the Bullet Nao over LoLA's socket, as a real Nao V6 would";
  c.usage = "--lola-socket PATH [--lockstep] [--cycles N] [--seed S] [--control-dt 0.012]";
  c.description =
      "Listens on PATH and serves one LoLA client (gaitcoach run --robot lola:PATH, or a team's\n"
      "own LoLA software) with the simulated robot: an 896-byte sensor map every cycle, answered\n"
      "by an actuator map. Real time by default (12 ms cycles; a late answer repeats the last\n"
      "command); with --lockstep the simulation advances one cycle per answer, as fast as the\n"
      "client answers, and a run is deterministic. Exits when the client leaves, after --cycles,\n"
      "or on SIGINT/SIGTERM, removing the socket file.";
  c.flags = {{"lola-socket", "PATH",
              "the Unix socket to listen on (the real robot's is /tmp/robocup)", ""},
             {"lockstep", "", "advance the simulation one cycle per answer (deterministic)", ""},
             {"cycles", "N", "stop after N sensor messages; 0 for no limit", "0"},
             {"start", "POSTURE",
              "crouch (the Nao's rest posture, in which a robot at stiffness 0 stays put: a "
              "client's stiffness ramp starts from 0) or stand",
              "crouch"}};
  append(c.flags, model_flags());
  std::vector<FlagSpec> sim = sim_flags();
  for (FlagSpec& f : sim) {
    if (f.name == "control-dt") f.default_value = "0.012";
  }
  append(c.flags, sim);
  c.run = run_sim_robot;
  return c;
}

}  // namespace gaitcoach::cli
