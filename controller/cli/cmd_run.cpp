#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/runtime/lola_wire.hpp"
#include "controller/runtime/run_loop.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/runtime/safety_leds.hpp"
#include "robot/error.hpp"
#include "robot/lola_client.hpp"
#include "sim/sim_robot.hpp"

namespace gaitcoach::cli {
namespace {

// The robot a run drives, chosen by --robot: what the run loop talks to, what owns it, and
// what is worth saying about the link afterwards. The loop itself never learns which it is.
struct RunRobot {
  std::string name;
  std::unique_ptr<RobotInterface> base;     // the simulation or the LoLA client
  std::unique_ptr<RobotInterface> wrapper;  // seen through it, if any; destroyed first
  RobotInterface* robot = nullptr;
  std::function<void(SafetyState, SafetyReason)> show_state;
  std::function<std::string()> link_report;
};

std::vector<std::string> sim_only_run_flags() {
  std::vector<std::string> names{"wire", "start"};
  for (const FlagSpec& f : model_flags()) names.push_back(f.name);
  for (const FlagSpec& f : sim_flags()) names.push_back(f.name);
  return names;
}

RunRobot sim_robot(const Args& args) {
  if (args.has("read-timeout")) {
    throw InputError("gaitcoach run: --read-timeout applies to --robot lola only");
  }
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  RunRobot r;
  auto sim = make_sim_robot(model, config);
  // As on the real robot, stiffness ramps up from 0: a robot standing at stiffness 0 falls, one
  // sitting in the crouch stays put until its legs are stiff enough to stand up.
  if (args.choice("start", {"crouch", "stand"}) == "crouch") sim->reset_posture(crouch_posture());
  r.base = std::move(sim);
  if (args.choice("wire", {"lola", "none"}) == "lola") {
    r.wrapper = std::make_unique<LolaWireRobot>(*r.base);
  }
  r.robot = r.wrapper ? r.wrapper.get() : r.base.get();
  r.name = "sim (seed " + std::to_string(config.seed) + ")";
  return r;
}

RunRobot lola_robot(const Args& args, const std::string& spec) {
  for (const std::string& name : sim_only_run_flags()) {
    if (args.has(name)) {
      throw InputError("gaitcoach run: --" + name + " applies to --robot sim only, not " + spec);
    }
  }
  LolaClientOptions options;
  if (spec.size() > 5) options.socket_path = spec.substr(5);
  options.read_timeout_s = args.positive("read-timeout");
  auto client = std::make_unique<LolaClient>(options);
  LolaClient* c = client.get();
  RunRobot r;
  r.name = "lola:" + options.socket_path.string();
  r.show_state = [c](SafetyState state, SafetyReason fault) {
    c->set_led_state(lola_led_state(state, fault));
  };
  r.link_report = [c] {
    const LolaClientStats s = c->stats();
    return "lola: " + std::to_string(s.messages) + " sensor messages (" +
           std::to_string(s.malformed) + " malformed, " + std::to_string(s.frames_skipped) +
           " skipped), " + std::to_string(s.commands_sent) + " commands sent, " +
           std::to_string(s.fallbacks_sent) + " fallback answers (controller late), " +
           std::to_string(s.lost_reads) + " lost reads";
  };
  r.base = std::move(client);
  r.robot = c;
  return r;
}

RunRobot make_run_robot(const Args& args) {
  const std::string spec = args.str("robot");
  if (spec == "sim") return sim_robot(args);
  if (spec == "lola" || (spec.rfind("lola:", 0) == 0 && spec.size() > 5)) {
    return lola_robot(args, spec);
  }
  throw InputError("gaitcoach run: --robot expects sim, lola or lola:PATH, got '" + spec + "'");
}

int run_run(const Args& args) {
  const std::filesystem::path cycle_dir = args.str("cycle");
  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  std::optional<std::filesystem::path> policy_dir;
  if (const auto p = args.maybe("policy-dir")) policy_dir = *p;
  const auto policy = make_policy(args.str("policy"), cycle, policy_dir);

  RunOptions options;
  options.seconds = args.number("seconds");
  if (options.seconds < 0) {
    throw InputError("gaitcoach run: --seconds must be >= 0 (0 runs until stopped), got " +
                     args.str("seconds"));
  }
  std::optional<std::filesystem::path> trajectory_path;
  if (const auto t = args.maybe("trajectory")) {
    trajectory_path = *t;
    const std::filesystem::path parent = trajectory_path->parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent)) {
      throw InputError("gaitcoach run: --trajectory " + *t + ": folder " + parent.string() +
                       " does not exist");
    }
  }
  TrialRows trajectory(TrialCsv::kRun);
  if (trajectory_path) options.record = [&trajectory](const TrialRecord& r) { trajectory.add(r); };

  RunRobot robot = make_run_robot(args);
  options.show_state = robot.show_state;
  // From here on Ctrl-C is a controlled stop: stiffness ramps down before the process exits.
  clear_stop_signal();
  install_stop_signal_handlers();
  std::cerr << "run: " << policy->name() << " on " << robot.name << ", "
            << robot.robot->cycle_s() * 1000.0 << " ms control cycle, walk cycle of "
            << cycle.cycle.T() << " x " << cycle.cycle.timestep_s * 1000.0 << " ms\n";
  const RunSummary summary = run_policy(*robot.robot, *policy, options);

  if (trajectory_path) write_csv(*trajectory_path, trajectory.table());
  std::cout << "run: stopped: " << summary.why() << "\n";
  if (robot.link_report) std::cout << robot.link_report() << "\n";
  return summary.end == RunEnd::kSafeState ? 3 : 0;
}

}  // namespace

Command run_command() {
  Command c;
  c.name = "run";
  c.summary = "walk a cycle on the simulated or the real Nao (LoLA), through the safety layer";
  c.usage =
      "--robot sim|lola[:PATH] --cycle CYCLE_DIR [--policy NAME] [--policy-dir DIR] "
      "[--seconds S] [--trajectory FILE.csv]";
  c.description =
      "Plays the cycle with the policy at the robot's own control rate (20 ms in the simulation\n"
      "by default, 12 ms on LoLA; the cycle keeps its timing, docs/playback.md) through the\n"
      "safety layer: joint and velocity limits, stiffness ramped up over 1 s, the safe state on a\n"
      "fall, a lost or malformed sensor stream or a critical battery. After --seconds, on a "
      "fault,\n"
      "or on SIGINT/SIGTERM, stiffness ramps down over 1 s and the run prints why it stopped.\n"
      "Exit status 0, or 3 when a fault stopped it. On LoLA the eyes and chest show green while\n"
      "walking, red in the safe state, blue when stopping on request (docs/real-robot.md).";
  c.flags = {
      {"robot", "ROBOT",
       "sim (the Bullet Nao in this process), lola (the real Nao's /tmp/robocup) or lola:PATH "
       "(another LoLA socket, e.g. gaitcoach sim-robot's)",
       "sim"},
      {"cycle", "CYCLE_DIR", "a cycle directory made by `gaitcoach capture`", ""},
      {"policy", "NAME", "open-loop, advised, or a learned policy (with --policy-dir)",
       "open-loop"},
      {"policy-dir", "DIR", "the learned policy", ""},
      {"seconds", "S", "robot time to walk before stopping; 0 walks until stopped", "0"},
      {"trajectory", "FILE.csv",
       "write time, commanded and measured positions of every control cycle", ""},
      {"read-timeout", "S", "lola: a sensor stream silent this long is lost (safe state)", "0.1"},
      {"wire", "MODE",
       "sim: lola passes frames and commands through LoLA's float32 wire format, so the run is "
       "bit-identical to one over sim-robot's socket; none keeps doubles",
       "lola"},
      {"start", "POSTURE",
       "sim: the robot's posture at the start, crouch (the Nao's rest posture) or stand",
       "crouch"}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_run;
  return c;
}

}  // namespace gaitcoach::cli
