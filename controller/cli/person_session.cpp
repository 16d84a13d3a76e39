#include "controller/cli/person_session.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/demonstration/demonstration_session.hpp"
#include "controller/demonstration/teach_on_robot.hpp"
#include "controller/policy/anomaly_gate.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/runtime/safety.hpp"
#include "controller/runtime/safety_leds.hpp"
#include "robot/error.hpp"
#include "robot/kinematics.hpp"
#include "robot/lola_client.hpp"
#include "sim/sim_robot.hpp"
#include "teacher_bot/person_teacher.hpp"
#include "teacher_bot/wiimote_device.hpp"

namespace gaitcoach::cli {
namespace {

// The synthetic teacher's flags, which a person's hands do not have.
constexpr const char* kBotOnlyFlags[] = {"reaction-delay",   "hand-noise",        "teacher-gain",
                                         "teacher-deadband", "teacher-lookahead", "watch",
                                         "threads"};

std::unique_ptr<HandSource> open_hands(const std::string& teacher) {
  if (teacher == "wiimote") return std::make_unique<WiimoteHandSource>();
  if (teacher.rfind("wiimote:", 0) == 0 && teacher.size() > 8) {
    return std::make_unique<WiimoteHandSource>(teacher.substr(8));
  }
  if (teacher.rfind("replay:", 0) == 0 && teacher.size() > 7) {
    return std::make_unique<ReplayHandSource>(std::filesystem::path(teacher.substr(7)));
  }
  throw InputError("--teacher expects bot, wiimote, wiimote:DEVICE or replay:FILE, got '" +
                   teacher + "'");
}

// A person's teacher that also ends the recording on Ctrl-C or SIGTERM, so that what was taught
// so far is written rather than lost.
template <typename Base>
class StoppableTeacher : public Base {
 public:
  using Base::Base;
  TeacherRequest request() const override {
    return stop_signal_received() ? TeacherRequest::kEndRecording : Base::request();
  }
};

// The line on stderr a person watches while teaching: where in the cycle, what the handles
// give, whether B is held and whether Algorithm 1's gate would correct here.
class StatusLine {
 public:
  StatusLine(const CycleDirectory& cycle, int smoothing_window, bool joints, bool enabled)
      : joints_(joints), enabled_(enabled), T_(cycle.cycle.T()) {
    try {
      gate_.emplace(gate_model(cycle, smoothing_window, "the demonstration smooths"));
    } catch (const InputError&) {
      // A cycle without a model of S smoothed this way: the line shows no gate.
    }
  }
  void show(const DemonstrateCycle& c, const PersonHands& hands) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const auto& k = c.correction;
    char text[256];
    const int digits = joints_ ? 3 : 1;
    std::snprintf(text, sizeof text,
                  "\rrun %d %6.1f s  t %3s/%d  %s L %+6.*f %+6.*f  R %+6.*f %+6.*f  %s  %s  ",
                  c.run + 1, c.time_s, c.t < 0 ? "-" : std::to_string(c.t).c_str(), T_,
                  joints_ ? "hip rad" : "feet mm", digits, k[0], digits, k[1], digits, k[2], digits,
                  k[3],
                  !hands.neutral_known() ? "press 1 (neutral)"
                  : hands.correcting()   ? "B held  "
                                         : "B up    ",
                  gate_text(c).c_str());
    std::cerr << text << std::flush;
  }
  void finish() {
    if (enabled_) std::cerr << "\n";
  }

 private:
  std::string gate_text(const DemonstrateCycle& c) const {
    if (!gate_ || c.t < 0) return "gate -     ";
    std::array<double, kSensorChannelCount> s{};
    s[kAccX] = c.sensors[0];
    s[kAccY] = c.sensors[1];
    return gate_->anomalous(c.t, s) ? "gate open  " : "gate closed";
  }
  bool joints_;
  bool enabled_;
  int T_;
  std::optional<AnomalyGate> gate_;
  std::chrono::steady_clock::time_point last_{};
};

std::vector<std::string> sim_only_session_flags() {
  std::vector<std::string> names{"pace", "view"};
  for (const FlagSpec& f : model_flags()) names.push_back(f.name);
  for (const FlagSpec& f : sim_flags()) names.push_back(f.name);
  return names;
}

}  // namespace

bool pace_is_wall(const Args& args, bool otherwise) {
  if (!args.has("pace")) return otherwise;
  return args.choice("pace", {"none", "wall"}) == "wall";
}

std::unique_ptr<LiveView> open_live_view(const Args& args, const RobotModel& model) {
  if (!args.has("view")) return nullptr;
  const int port = static_cast<int>(args.integer("view", 0, 65535));
  auto view = std::make_unique<LiveView>(port, model);
  std::cerr << "view: http://127.0.0.1:" << view->port() << "/" << std::endl;
  return view;
}

RobotFactory shown_robots(const RobotModel& model, const SimConfig& config, LiveView* view,
                          WallClock* wall) {
  return [&model, config, view, wall](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    SimConfig c = config;
    c.seed = seed;
    auto sim = make_sim_robot(model, c);
    std::unique_ptr<ObservedRobot> robot;
    if (view) {
      robot = std::make_unique<ViewedRobot>(std::move(sim), *view);
    } else {
      robot = std::move(sim);
    }
    if (wall) robot = std::make_unique<PacedRobot>(std::move(robot), *wall);
    return robot;
  };
}

int run_person_demonstrate(const Args& args) {
  const std::string teacher_spec = args.str("teacher");
  for (const char* flag : kBotOnlyFlags) {
    if (args.has(flag)) {
      throw InputError(std::string("--") + flag + " is the synthetic teacher's (--teacher bot); " +
                       "a person's hands take --teacher-param " + "filter_s=..., ...");
    }
  }
  const bool joints = args.choice("interface", {"feet", "joints"}) == "joints";
  const std::string robot_spec = args.str("robot");
  const bool on_lola = robot_spec == "lola" || robot_spec.rfind("lola:", 0) == 0;
  if (!on_lola && robot_spec != "sim") {
    throw InputError("--robot expects sim, lola or lola:PATH, got '" + robot_spec + "'");
  }
  if (on_lola) {
    for (const std::string& name : sim_only_session_flags()) {
      if (args.has(name)) {
        throw InputError("--" + name + " applies to --robot sim only, not " + robot_spec);
      }
    }
  } else if (args.has("read-timeout")) {
    throw InputError("--read-timeout applies to --robot lola only");
  }
  if (joints && args.has("gamma")) {
    throw InputError(
        "--gamma is the feet interface's; --interface joints takes --teacher-param "
        "joint_rad_per_handle_rad=...");
  }

  PersonOptions options;
  if (args.has("gamma")) options.gamma_mm_per_rad = args.positive("gamma");
  for (const auto& [name, value] : args.named_numbers("teacher-param")) {
    set_person_option(options, name, value);
  }
  DemonstrateSpec spec;
  // A person teaches one session at a time unless asked for more: Home then ends the command.
  spec.sessions = args.has("sessions") ? static_cast<int>(args.integer("sessions", 1, 1000)) : 1;
  spec.minutes = args.positive("minutes");
  spec.course_m = args.positive("course");
  spec.smoothing_window = static_cast<int>(args.integer("smoothing", 1, 1000));

  const std::filesystem::path cycle_path = args.str("cycle");
  const std::filesystem::path out_dir = args.str("out");
  const CycleDirectory cycle = load_cycle_directory(cycle_path);
  // Opened last before the sessions: a missing controller or a bad file stops here, with
  // nothing written.
  const std::unique_ptr<HandSource> hands = open_hands(teacher_spec);
  // Refuses bad options before anything runs.
  PersonHands{*hands, options};

  const bool tty = isatty(STDERR_FILENO);
  StatusLine status(cycle, spec.smoothing_window, joints, tty);
  const auto cycle_dir = relative_cycle_dir(out_dir, cycle_path);
  clear_stop_signal();
  install_stop_signal_handlers();
  std::cerr << "demonstrate: " << hands->kind() << " " << hands->describe()
            << ": hold the handles in their neutral pose and press 1; hold B to correct, A ends "
            << (on_lola ? "a run (and starts the next)" : "a run") << ", Home the session"
            << std::endl;

  DemoDirectory demo;
  std::size_t runs = 0, points = 0;
  int fell = 0;
  const auto keep = [&](const auto& recording, const auto& teacher, double control_dt_s) {
    demo = demo_directory(recording, teacher, spec, control_dt_s, cycle.cycle.T(), cycle_dir);
    runs = recording.runs.size();
    fell = recording.falls();
    points = recording.demonstrations.size();
  };

  if (on_lola) {
    LolaClientOptions lola;
    if (robot_spec.size() > 5) lola.socket_path = robot_spec.substr(5);
    lola.read_timeout_s = args.positive("read-timeout");
    LolaClient client(lola);
    RobotDemonstrateSpec rspec;
    rspec.minutes = spec.minutes;
    rspec.smoothing_window = spec.smoothing_window;
    rspec.playback = spec.playback;
    rspec.run.show_state = [&client](SafetyState state, SafetyReason fault) {
      client.set_led_state(lola_led_state(state, fault));
    };
    spec.seed = 0;
    RobotDemonstration how;
    const auto said = [&](auto& teacher) {
      return [&] {
        status.finish();
        std::cerr << "demonstrate: robot at rest; press A to start a run, Home to end" << std::endl;
        return wait_for_teacher(teacher);
      };
    };
    if (joints) {
      StoppableTeacher<PersonHipTeacher> teacher(*hands, options);
      const DemonstrateObserver observe = [&](const DemonstrateCycle& c) {
        status.show(c, teacher.hands());
      };
      keep(record_joint_demonstrations_on_robot(client, cycle.cycle, teacher, rspec, said(teacher),
                                                observe, &how),
           teacher, client.cycle_s());
    } else {
      StoppableTeacher<PersonTeacher> teacher(*hands, options);
      const DemonstrateObserver observe = [&](const DemonstrateCycle& c) {
        status.show(c, teacher.hands());
      };
      const NaoKinematics kinematics(load_model(args));
      keep(record_demonstrations_on_robot(client, cycle.cycle, teacher, kinematics, rspec,
                                          said(teacher), observe, &how),
           teacher, client.cycle_s());
    }
    status.finish();
    for (const RunSummary& s : how.summaries) std::cout << "run: stopped: " << s.why() << "\n";
    demo.info["robot"] = "lola:" + lola.socket_path.string();
  } else {
    const RobotModel model = load_model(args);
    const SimConfig config = sim_config(args);
    spec.seed = config.seed;
    const NaoKinematics kinematics(model);
    std::unique_ptr<LiveView> view = open_live_view(args, model);
    const bool wall_clock = pace_is_wall(args, hands->kind() == "wiimote");
    WallClock wall;
    const RobotFactory factory =
        shown_robots(model, config, view.get(), wall_clock ? &wall : nullptr);
    if (joints) {
      StoppableTeacher<PersonHipTeacher> teacher(*hands, options);
      const DemonstrateObserver observe = [&](const DemonstrateCycle& c) {
        status.show(c, teacher.hands());
      };
      keep(record_joint_demonstrations(cycle.cycle, factory, teacher, spec, {}, observe), teacher,
           config.control_dt_s);
    } else {
      StoppableTeacher<PersonTeacher> teacher(*hands, options);
      const DemonstrateObserver observe = [&](const DemonstrateCycle& c) {
        status.show(c, teacher.hands());
      };
      keep(record_demonstrations(cycle.cycle, factory, teacher, kinematics, spec, {}, observe),
           teacher, config.control_dt_s);
    }
    status.finish();
    demo.info["robot"] = "sim";
    demo.info["pace"] = wall_clock ? "wall" : "none";
  }
  demo.info["teacher_hands"] = hands->describe();
  save_demo_directory(out_dir, demo);
  std::cout << runs << " runs, " << fell << " falls, " << points << " points; wrote "
            << (out_dir / (joints ? "joint_demonstrations.csv" : "demonstrations.csv")).string()
            << "\n";
  return 0;
}

}  // namespace gaitcoach::cli
