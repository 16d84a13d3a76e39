#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/sim_factory.hpp"
#include "controller/cli/uses.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/evaluation/rescue.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::cli {
namespace {

// "3,2,1.5" -> {3, 2, 1.5}; names the flag and the bad piece.
std::vector<double> number_list(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string piece;
  while (std::getline(in, piece, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(piece, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (piece.empty() || used != piece.size() || !std::isfinite(v)) {
      throw InputError("--" + flag + ": '" + piece + "' in '" + text + "' is not a number");
    }
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--" + flag + " needs at least one number");
  return out;
}

// "NAME=LX,LY,RX,RY" (mm) -> a shift.
RescueShift parse_shift(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--shift '" + text + "': expected NAME=LX,LY,RX,RY (millimetres)");
  }
  const auto mm = number_list("shift", text.substr(eq + 1));
  if (mm.size() != 4) {
    throw InputError("--shift '" + text + "': expected four numbers, LX,LY,RX,RY (millimetres)");
  }
  return {text.substr(0, eq), FootCorrection::from_array({mm[0], mm[1], mm[2], mm[3]})};
}

int run_rescue(const Args& args) {
  const std::filesystem::path cycle_dir = args.str("cycle");
  if (cycle_dir.empty()) throw InputError("--cycle is required: a cycle directory");
  const std::filesystem::path out = args.str("out");
  if (out.empty()) throw InputError("--out is required: the directory for rescue.json");
  RescueSpec spec;
  spec.trials.trials = static_cast<int>(args.integer("trials", 1, 100000));
  spec.trials.course_m = args.positive("course");
  spec.trials.threads = static_cast<int>(args.integer("threads", 1, 256));
  spec.trials.max_time_s = args.positive("max-seconds");
  spec.leads_s = number_list("leads", args.str("leads"));
  for (double lead : spec.leads_s) {
    if (lead < 0) throw InputError("--leads: a lead must not be negative");
  }
  if (args.has("shift")) {
    spec.shifts.clear();
    for (const auto& s : args.all("shift")) spec.shifts.push_back(parse_shift(s));
  }
  spec.ramp_s = args.number("ramp");
  spec.hold_s = args.number("hold");
  if (spec.ramp_s < 0 || spec.hold_s < 0) {
    throw InputError("--ramp and --hold must be non-negative numbers of seconds");
  }
  spec.saved_after_s = args.positive("saved-after");

  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  const RobotModel model = load_model(args);
  const SimConfig config = sim_config(args);
  spec.trials.seed = config.seed;
  const NaoKinematics kinematics(model);
  const auto trials = probe_rescues(cycle.cycle, kinematics, sim_factory(model, config), spec);
  nlohmann::ordered_json j = to_json(trials, spec);
  j["cycle"] = cycle_dir.string();
  std::filesystem::create_directories(out);
  write_file_atomic(out / "rescue.json", j.dump(2) + "\n");

  const int falls = j["falls"].get<int>();
  std::cout << falls << " of " << spec.trials.trials << " open-loop trials fell";
  if (falls == 0) {
    std::cout << "; nothing to rescue. Wrote " << (out / "rescue.json").string() << "\n";
    return 0;
  }
  std::cout << ". Falls saved by each shift, given that long before the fall:\n";
  std::printf("%-18s", "shift");
  for (double lead : spec.leads_s) std::printf(" %7.2f s", lead);
  std::printf("\n");
  // rescue.json's counts, lead by lead for each shift.
  const auto& saved = j["saved"];
  for (std::size_t s = 0; s < spec.shifts.size(); ++s) {
    std::printf("%-18s", spec.shifts[s].name.c_str());
    for (std::size_t l = 0; l < spec.leads_s.size(); ++l) {
      std::printf(" %4d/%-4d", saved[l * spec.shifts.size() + s]["saved"].get<int>(), falls);
    }
    std::printf("\n");
  }
  std::cout << "wrote " << (out / "rescue.json").string() << "\n";
  return 0;
}

}  // namespace

Command rescue_command() {
  Command c;
  c.name = "rescue";
  c.summary = "find which foot displacement, given how early, saves a cycle's falls";
  c.usage = "--cycle DIR --out DIR [--trials 10] [--seed S] [--leads 3,2,1,0.5] [--shift ...]";
  c.description =
      "Plays the cycle open loop on seeded trials, as evaluate does. For every trial that\n"
      "falls it replays the same seed with one displacement of both feet (the teacher's\n"
      "channel, through FK/IK) ramped in over --ramp seconds, held for --hold and ramped out,\n"
      "starting each --leads seconds before the fall. A replay that walks --saved-after seconds\n"
      "past the original fall, or finishes the course, saved it. Up to the displacement every\n"
      "replay is the trial that fell: the simulation is deterministic. Writes DIR/rescue.json\n"
      "and prints how many falls each shift saved at each lead.";
  c.flags = {{"cycle", "DIR", "cycle directory to play (from capture, or advised)", ""},
             {"trials", "N", "number of seeded open-loop trials", "10"},
             {"course", "M", "course length in metres", "11.3"},
             {"max-seconds", "S", "simulated time limit of a trial", "600"},
             {"threads", "N", "trials run in parallel", std::to_string(default_threads())},
             {"leads", "S,S,...", "seconds before the fall the displacement starts", "3,2,1,0.5"},
             {"shift", "NAME=LX,LY,RX,RY",
              "a displacement of the feet in mm (left X, left Y, right X, right Y); replaces the "
              "default set: both feet forward and back 10/20/30, left and right 10, 10 wider",
              "", true},
             {"ramp", "S", "seconds over which the displacement comes in and goes out", "0.2"},
             {"hold", "S", "seconds the displacement is held", "1.5"},
             {"saved-after", "S", "seconds past the original fall a saved replay walks", "30"},
             {"out", "DIR", "output directory (rescue.json)", ""}};
  append(c.flags, model_flags());
  append(c.flags, sim_flags());
  c.run = run_rescue;
  return c;
}

}  // namespace gaitcoach::cli
