#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "controller/advice/advice_session.hpp"
#include "controller/cli/command.hpp"
#include "controller/cli/live_view.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/person_session.hpp"
#include "controller/cli/uses.hpp"
#include "controller/demonstration/demonstration_session.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/runtime/paced_robot.hpp"
#include "robot/error.hpp"
#include "robot/kinematics.hpp"
#include "sim/sim_robot.hpp"
#include "teacher_bot/bot_teacher.hpp"

namespace gaitcoach::cli {
namespace {

// The watch before the sessions runs on seeds S + this onward, which no session run reaches.
constexpr std::uint64_t kWatchSeedOffset = 1000000;

int run_demonstrate(const Args& args) {
  const std::filesystem::path cycle_path = args.str("cycle");
  if (cycle_path.empty()) throw InputError("--cycle is required: a cycle directory from capture");
  const std::filesystem::path out_dir = args.str("out");
  if (out_dir.empty()) throw InputError("--out is required: the demonstration directory to write");
  if (args.str("teacher") != "bot") return run_person_demonstrate(args);
  if (args.str("robot") != "sim") {
    throw InputError("--robot " + args.str("robot") +
                     ": the synthetic teacher (--teacher bot) watches the simulation's ground "
                     "truth and teaches only --robot sim; on a real robot a person teaches "
                     "(--teacher wiimote)");
  }
  if (args.has("read-timeout")) throw InputError("--read-timeout applies to --robot lola only");
  const bool wall_clock = pace_is_wall(args, false);
  const bool joints = args.choice("interface", {"feet", "joints"}) == "joints";
  if (joints) {
    for (const char* flag : {"gamma", "teacher-gain", "teacher-deadband", "teacher-lookahead"}) {
      if (args.has(flag)) {
        throw InputError(std::string("--") + flag +
                         " is the feet interface's; --interface joints has only the lean trim "
                         "(--teacher-param lean_pitch_joint_gain=..., ...)");
      }
    }
  }

  DemonstrateSpec spec;
  spec.sessions = static_cast<int>(args.integer("sessions", 1, 1000));
  spec.minutes = args.positive("minutes");
  spec.course_m = args.positive("course");
  spec.smoothing_window = static_cast<int>(args.integer("smoothing", 1, 1000));
  BotTeacherOptions teacher_options;
  teacher_options.gamma_mm_per_rad = args.positive("gamma");
  teacher_options.hands.reaction_delay_s = args.number("reaction-delay");
  teacher_options.hands.noise_rad = args.number("hand-noise");
  if (teacher_options.hands.reaction_delay_s < 0) {
    throw InputError("--reaction-delay must be a non-negative number of seconds");
  }
  if (teacher_options.hands.noise_rad < 0) {
    throw InputError("--hand-noise must be a non-negative number of radians");
  }
  // The decision rule (teacher_bot/bot_teacher.hpp); BotTeacher refuses values out of range.
  teacher_options.roll_gain_mm_per_rad = teacher_options.pitch_gain_mm_per_rad =
      args.number("teacher-gain");
  teacher_options.roll_deadband_rad = teacher_options.pitch_deadband_rad =
      args.number("teacher-deadband");
  teacher_options.lookahead_s = args.number("teacher-lookahead");
  const int watch = static_cast<int>(args.integer("watch", 0, 1000));
  const int threads = static_cast<int>(args.integer("threads", 1, 256));

  for (const auto& [name, value] : args.named_numbers("teacher-param")) {
    set_bot_teacher_option(teacher_options, name, value);
  }
  // Refuses bad options before any simulation.
  if (joints) {
    BotHipTeacher{teacher_options};
  } else {
    BotTeacher{teacher_options};
  }

  const CycleDirectory cycle = load_cycle_directory(cycle_path);
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  spec.seed = config.seed;
  const NaoKinematics kinematics(model);
  const RobotFactory factory = [&](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    SimConfig c = config;
    c.seed = seed;
    return make_sim_robot(model, c);
  };
  // Seen by a person (--view, --pace wall), the sessions' robots; the watch is not shown.
  std::unique_ptr<LiveView> view = open_live_view(args, model);
  WallClock wall;
  const RobotFactory session_factory =
      shown_robots(model, config, view.get(), wall_clock ? &wall : nullptr);
  // The teacher first watches the walk uncorrected, as the person did in phase 2, to know how it
  // looks going well; on seeds the sessions do not use.
  nlohmann::json watch_log = nullptr;
  if (watch > 0) {
    AdviseSpec watch_spec;
    watch_spec.trials = watch;
    watch_spec.seed = spec.seed + kWatchSeedOffset;
    watch_spec.course_m = spec.course_m;
    watch_spec.threads = threads;
    watch_spec.max_time_s = std::min(watch_spec.max_time_s, 60.0 * spec.minutes);
    const WatchedExecution watched = watch_execution(cycle.cycle, factory, watch_spec);
    // A lean reference given with --teacher-param stays: know_walk fills only unknown ones.
    const auto tilt = know_walk(teacher_options, watched.seen);
    watch_log = teacher_watch_info(static_cast<std::size_t>(watch), watch_spec.seed, tilt);
    watch_log["max_seconds"] = watch_spec.max_time_s;
    if (tilt) {
      std::cout << "watched " << watch << " run(s): the walk's mean tilt, roll " << tilt->roll_rad
                << " rad, pitch " << tilt->pitch_rad << " rad over " << tilt->seconds << " s\n";
    } else {
      std::cout << "watched " << watch << " run(s): none walked well for any time; the teacher "
                << "takes its lean reference from each run's first seconds\n";
    }
  }
  const bool tty = isatty(STDERR_FILENO);
  const DemonstrateProgress progress = [&](int session, double used_s, double budget_s,
                                           std::size_t points) {
    if (!tty) return;
    std::cerr << "\rdemonstrate: session " << session + 1 << "/" << spec.sessions << ", "
              << static_cast<int>(used_s) << "/" << static_cast<int>(budget_s) << " s, " << points
              << " points" << std::flush;
  };
  const auto cycle_dir = relative_cycle_dir(out_dir, cycle_path);
  DemoDirectory demo;
  std::size_t runs = 0, points = 0;
  int fell = 0;
  const auto keep = [&](const auto& recording, const auto& teacher) {
    demo =
        demo_directory(recording, teacher, spec, config.control_dt_s, cycle.cycle.T(), cycle_dir);
    runs = recording.runs.size();
    fell = recording.falls();
    points = recording.demonstrations.size();
  };
  if (joints) {
    BotHipTeacher teacher(teacher_options, spec.seed);
    keep(record_joint_demonstrations(cycle.cycle, session_factory, teacher, spec, progress),
         teacher);
  } else {
    BotTeacher teacher(teacher_options, spec.seed);
    keep(record_demonstrations(cycle.cycle, session_factory, teacher, kinematics, spec, progress),
         teacher);
  }
  if (tty) std::cerr << "\n";
  // What the teacher watched before the sessions (null: nothing; its lean reference is then
  // taken from each run's first seconds).
  demo.info["teacher_watch"] = watch_log;
  save_demo_directory(out_dir, demo);

  std::cout << spec.sessions << " session(s) of " << spec.minutes << " min: " << runs << " runs, "
            << fell << " falls, " << points << " points; wrote "
            << (out_dir / (joints ? "joint_demonstrations.csv" : "demonstrations.csv")).string()
            << "\n";
  return 0;
}

}  // namespace

Command demonstrate_command() {
  Command c;
  c.name = "demonstrate";
  c.summary = "record the teacher's real-time corrections on a walk cycle (phase 3)";
  c.usage =
      "--cycle DIR --teacher bot|wiimote[:DEVICE]|replay:FILE --minutes M --seed S --out DEMO_DIR "
      "[--sessions N] [--watch N] [--interface feet|joints] [--robot sim|lola[:PATH]] "
      "[--pace none|wall] [--view PORT]";
  c.description =
      "The synthetic teacher first watches --watch runs of the cycle uncorrected, to know how\n"
      "the walk looks going well. Then the cycle plays on the simulated Nao while the teacher\n"
      "watches it and tilts a simulated Wiimote and Nunchuk (gamma mm of foot displacement per\n"
      "radian; a reaction delay, imprecise hands, limited range and rate). Every control cycle\n"
      "the correction is applied to the feet through FK/IK and recorded with the smoothed\n"
      "accelerometer as <t, S, C>. A fall, or the end of the field, ends a run; the session goes\n"
      "on with a fresh robot on the next seed until its simulated minutes are used. Writes\n"
      "DEMO_DIR/demonstrations.csv and DEMO_DIR/demo.json.\n"
      "\n"
      "With --interface joints the handles work as in the AAMAS paper: rolling or pitching one\n"
      "bends that half of the robot (the Nunchuk the left hip roll and pitch, the Wiimote the\n"
      "right), and the teacher's lean trim bends both hips against the lean. The offsets are\n"
      "added to the hip commands and recorded in DEMO_DIR/joint_demonstrations.csv, for\n"
      "`gaitcoach train --joint-demos`.\n"
      "\n"
      "With --teacher wiimote a person corrects through a real Wiimote and Nunchuk (hid-wiimote,\n"
      "libxwiimote): tilting a handle forward moves its foot forward, rolling it moves the foot\n"
      "sideways (joints: bends that hip). Hold B to correct (let go: the correction returns to\n"
      "zero), press 1 holding the handles in their neutral pose, A to end a run (on the real\n"
      "robot: to start the next), Home to end the session. --teacher replay:FILE plays a stream\n"
      "recorded by `gaitcoach record-hands` through the same code. On --robot sim the robot runs\n"
      "at wall-clock time (--pace wall, the default for wiimote) and --view PORT serves it as a\n"
      "live picture on http://127.0.0.1:PORT/; on --robot lola it walks through the safety\n"
      "layer of `gaitcoach run`. The line on stderr shows the cycle position, the correction, B\n"
      "and Algorithm 1's gate (the smoothed S outside mu +- 3 sigma). docs/teacher.md.";
  c.flags = {
      {"cycle", "DIR", "cycle directory to play (from capture, or advised)", ""},
      {"teacher", "NAME",
       "who corrects: bot (the synthetic teacher), wiimote[:DEVICE] (a person with a real "
       "Wiimote and Nunchuk; DEVICE a /sys/bus/hid/devices/... path, else the first "
       "found) or replay:FILE (a record-hands stream)",
       "bot"},
      {"robot", "ROBOT",
       "sim (the simulated Nao), lola (the real Nao's /tmp/robocup) or lola:PATH; lola "
       "only with a person at the handles",
       "sim"},
      {"pace", "MODE",
       "sim: wall keeps each control cycle at its real duration, none runs as fast as it "
       "can (default: wall for wiimote, none otherwise)",
       ""},
      {"view", "PORT",
       "sim: serve the robot's side and front views as a live Motion-JPEG page on "
       "http://127.0.0.1:PORT/ (0: any free port)",
       ""},
      {"read-timeout", "S", "lola: a sensor stream silent this long is lost (safe state)", "0.1"},
      {"interface", "NAME",
       "what the handles move: feet (the RoboCup paper's foot displacements) or joints "
       "(the AAMAS paper's hip roll and pitch offsets)",
       "feet"},
      {"sessions", "N", "demonstration sessions (a person at the handles: 1 unless given)", "2"},
      {"minutes", "M", "simulated minutes of each session", "18"},
      {"course", "M", "metres of field: a run that gets there ends", "11.3"},
      {"smoothing", "N", "control cycles of the accelerometer's running mean", "5"},
      {"gamma", "MM", "mm of foot displacement per radian of handle rotation", "50"},
      {"reaction-delay", "S", "the teacher's reaction delay in seconds", "0.25"},
      {"hand-noise", "RAD", "standard deviation of the teacher's hand imprecision", "0.02"},
      {"teacher-gain", "MM_PER_RAD",
       "feet moved per radian of predicted tilt (the fast part of the rule; 0: off)", "0"},
      {"teacher-deadband", "RAD", "predicted tilt the teacher lets pass", "0.04"},
      {"teacher-lookahead", "S", "how far ahead the teacher predicts the tilt", "0.05"},
      {"teacher-param", "NAME=VALUE",
       "set any option of the teacher by the name demo.json logs (after the flags above; "
       "a person's: filter_s, max_rate_radps, range_rad, gamma_mm_per_rad, "
       "joint_rad_per_handle_rad)",
       "", true},
      {"watch", "N",
       "runs the teacher first watches uncorrected (seeds S+1000000.., each at most a "
       "session long), to know the walk's lean; 0: it judges the lean against each run's "
       "first seconds",
       "5"},
      {"threads", "N", "watched runs played in parallel", std::to_string(default_threads())},
      {"out", "DIR", "demonstration directory to write", ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_demonstrate;
  return c;
}

}  // namespace gaitcoach::cli
