#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "controller/cli/command.hpp"
#include "controller/cli/model_flags.hpp"
#include "controller/cli/uses.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/train.hpp"
#include "robot/error.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::cli {
namespace {

double fraction(const Args& args, const std::string& name) {
  const double v = args.number(name);
  if (!(v >= 0 && v < 1)) {
    throw InputError("gaitcoach train: --" + name + " must be in [0, 1), got " + args.str(name));
  }
  return v;
}

int run_train(const Args& args) {
  const std::filesystem::path demo_dir = args.str("demos");
  const std::filesystem::path out_dir = args.str("out");
  if (demo_dir.empty()) throw InputError("gaitcoach train: --demos DEMO_DIR is required");
  if (out_dir.empty()) throw InputError("gaitcoach train: --out POLICY_DIR is required");

  SelectionOptions selection;
  selection.rule = selection_rule_from_string(args.choice("selection", {"cycles", "points"}));
  selection.horizon_cycles = args.positive("horizon-cycles");
  selection.min_recovery = fraction(args, "min-recovery");
  selection.min_deviation_sigma = args.number("min-deviation");
  if (selection.min_deviation_sigma < 0) {
    throw InputError("gaitcoach train: --min-deviation must be >= 0, got " +
                     args.str("min-deviation"));
  }
  selection.no_fall_s = args.number("no-fall-seconds");
  if (selection.no_fall_s < 0) {
    throw InputError("gaitcoach train: --no-fall-seconds must be >= 0, got " +
                     args.str("no-fall-seconds"));
  }
  const bool select = !args.has("keep-all");

  const DemoDirectory demo = load_demo_directory(demo_dir);
  const std::filesystem::path cycle_dir = resolved_cycle_dir(demo_dir, demo);
  const CycleDirectory cycle = load_cycle_directory(cycle_dir);
  const NaoKinematics kinematics(load_model(args));
  TrainSpec spec;
  spec.selection = selection;
  spec.select = select;
  if (args.has("smoothing")) {
    spec.smoothing_window = static_cast<int>(args.integer("smoothing", 1, 100000));
  }
  std::optional<JointDemoSource> joints;
  if (const auto joint_dir = args.maybe("joint-demos")) {
    joints = JointDemoSource{load_demo_directory(*joint_dir), *joint_dir};
  }
  const TrainOutcome trained =
      train_policy(demo, demo_dir, cycle, cycle_dir, kinematics, spec, out_dir, joints);

  const auto& r = trained.selection;
  std::cout << "selected " << r.kept << " of " << r.total << " demonstration points";
  if (select && selection.rule == SelectionRule::kCycles) {
    std::cout << " in " << r.cycles_kept << " of " << r.cycles << " whole cycles";
  }
  if (select) {
    std::cout << " (dropped: " << r.zero_correction << " zero corrections, " << r.near_mean
              << " near the stable walk, " << r.before_fall << " before a fall, " << r.unjudged
              << " at a run's end, " << r.no_recovery << " without recovery)";
  }
  std::cout << "\nLWR policy over T = " << trained.T << " cycle positions"
            << (trained.regularised ? ", covariance regularised" : "") << "; sensor-joint model on "
            << trained.sensor_joint_points << " points "
            << (joints ? "of the joint demonstrations" : "of the foot demonstrations through FK/IK")
            << "; wrote " << out_dir.string() << "\n";
  return 0;
}

}  // namespace

Command train_command() {
  Command c;
  c.name = "train";
  c.summary = "select good demonstrations and fit the LWR correction policy";
  c.usage = "--demos DEMO_DIR --out POLICY_DIR [--joint-demos JOINT_DEMO_DIR]";
  c.description =
      "Reads DEMO_DIR (demonstrations.csv and demo.json, which names the cycle directory whose\n"
      "sensor model mu(t), sigma(t) the demonstrations were recorded against), keeps the whole\n"
      "cycles whose corrections were followed by the accelerometer coming back toward mu(t)\n"
      "without a fall (--selection points: point by point; docs/deviations.md), and fits\n"
      "locally weighted regression with the papers' kernel, exp(-Mahalanobis distance), over\n"
      "them. Writes POLICY_DIR/policy.json (covariance, counts, selection)\n"
      "and POLICY_DIR/demonstrations.csv (the points kept), and the AAMAS paper's sensor-joint\n"
      "model fitted on every point in joint space (POLICY_DIR/sensor_joint.json): on the\n"
      "hip offsets of --joint-demos (demonstrate --interface joints) when given, else on the\n"
      "foot demonstrations turned into hip changes through FK/IK.";
  c.flags = {
      {"demos", "DEMO_DIR", "demonstration directory", ""},
      {"out", "POLICY_DIR", "policy directory to write", ""},
      {"selection", "RULE",
       "cycles (whole cycles, each judged by the next: the stand-in for the papers' eye) or "
       "points (each point judged --horizon-cycles later, the rule before issue 19)",
       "cycles"},
      {"smoothing", "W",
       "smooth S again over W control cycles from the demonstrations' raw readings (default: "
       "as recorded)",
       ""},
      {"horizon-cycles", "F", "points: look this fraction of a cycle ahead for the recovery",
       "0.25"},
      {"min-recovery", "F",
       "the sensors' deviation (of the next cycle, or of the point a horizon later) must shrink "
       "by this fraction",
       "0.25"},
      {"min-deviation", "SIGMAS", "keep only corrections given this far off the stable walk", "1"},
      {"no-fall-seconds", "S", "drop corrections this close before a fall", "1"},
      {"keep-all", "", "fit on every demonstration point, without selection", ""},
      {"joint-demos", "DIR",
       "demonstrations through the joints (demonstrate --interface joints) to fit the "
       "sensor-joint model on; S smoothed as in DEMO_DIR",
       ""},
  };
  append(c.flags, model_flags());
  c.run = run_train;
  return c;
}

}  // namespace gaitcoach::cli
