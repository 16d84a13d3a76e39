#include "controller/policy/train.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

// Every point's cycle position lies in the cycle trained for; `file` is the CSV the points came
// from, its line named in the error.
template <typename Point>
void check_cycle_positions(const std::vector<Point>& points, const std::filesystem::path& file,
                           int T, const std::filesystem::path& cycle_dir) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].t >= T) {
      throw InputError(file.string() + ":" + std::to_string(i + 2) + ": column 't': " +
                       std::to_string(points[i].t) + " is outside the walk cycle of " +
                       cycle_dir.string() + " (T = " + std::to_string(T) + ")");
    }
  }
}

// The selection and the LWR policy on foot demonstrations whose S was smoothed over `window`.
Selection select_for(const DemonstrationSet& points, const std::filesystem::path& demo_dir,
                     const CycleDirectory& cycle, int window, const TrainSpec& spec) {
  if (!spec.select) {
    Selection all;
    all.kept = points;
    all.report.rule = "none";
    all.report.total = all.report.kept = points.size();
    return all;
  }
  // The deviation of S from the stable walk is judged as the gate will judge it: against the
  // stable walk's readings smoothed as S was.
  const SensorModel& stable =
      gate_model(cycle, window, (demo_dir / "demo.json").string() + ": the demonstrations smooth");
  return select_good_examples(points, stable, cycle.cycle.timestep_s, spec.selection);
}

}  // namespace

LwrPolicy refit_lwr_policy(const std::filesystem::path& policy_dir, int smoothing_window,
                           LwrKernel kernel) {
  const nlohmann::json info = load_policy_info(policy_dir);
  const std::string where = (policy_dir / "policy.json").string();
  for (const char* key : {"demos", "cycle_dir"}) {
    if (!info.contains(key) || !info[key].is_string()) {
      throw InputError(where + ": no \"" + key +
                       "\" to refit the policy from (train it again with gaitcoach train)");
    }
  }
  const std::filesystem::path demo_dir = info["demos"].get<std::string>();
  const DemoDirectory demo = load_demo_directory(demo_dir);
  const CycleDirectory cycle = load_cycle_directory(info["cycle_dir"].get<std::string>());
  TrainSpec spec;
  spec.select = info.contains("selection") && info["selection"].is_object();
  if (spec.select) spec.selection = selection_options_from_json(info["selection"], where);
  const DemonstrationSet points = resmoothed(demo.demonstrations, smoothing_window);
  const Selection chosen = select_for(points, demo_dir, cycle, smoothing_window, spec);
  return LwrPolicy(cycle.cycle.T(), chosen.kept.points, kernel);
}

TrainOutcome train_policy(const DemoDirectory& demo, const std::filesystem::path& demo_dir,
                          const CycleDirectory& cycle, const std::filesystem::path& cycle_dir,
                          const NaoKinematics& kinematics, const TrainSpec& spec,
                          const std::filesystem::path& out_dir,
                          const std::optional<JointDemoSource>& joints) {
  const int T = cycle.cycle.T();
  if (demo.interface != DemoInterface::kFeet) {
    throw InputError(
        (demo_dir / "demo.json").string() +
        ": demonstrations through the joints (the AAMAS interface); train learns "
        "Algorithm 1 from foot demonstrations and takes joint ones with --joint-demos");
  }
  // Algorithm 1 must smooth S as the demonstrations did: the policy carries the window.
  const int demo_window = demonstration_smoothing_window(demo, demo_dir);
  const int smoothing_window = spec.smoothing_window.value_or(demo_window);
  check_cycle_positions(demo.demonstrations.points, demo_dir / "demonstrations.csv", T, cycle_dir);
  const DemonstrationSet points = smoothing_window == demo_window
                                      ? demo.demonstrations
                                      : resmoothed(demo.demonstrations, smoothing_window);
  const Selection chosen = select_for(points, demo_dir, cycle, smoothing_window, spec);
  const LwrPolicy policy(T, chosen.kept.points);
  std::vector<SensorJointExample> joint_points;
  if (joints) {
    const auto info = (joints->dir / "demo.json").string();
    if (joints->demo.interface != DemoInterface::kJoints) {
      throw InputError(info +
                       ": foot demonstrations; --joint-demos takes demonstrations through "
                       "the joints (gaitcoach demonstrate --interface joints)");
    }
    // The sensor-joint policy smooths S with the policy's one window.
    const int window = demonstration_smoothing_window(joints->demo, joints->dir);
    if (window != demo_window) {
      throw InputError(info + ": S smoothed over " + std::to_string(window) +
                       " control cycles, but the foot demonstrations in " + demo_dir.string() +
                       " over " + std::to_string(demo_window) +
                       "; the policy smooths as both did, so they must agree");
    }
    const auto joint_demos = smoothing_window == window
                                 ? joints->demo.joint_demonstrations
                                 : resmoothed(joints->demo.joint_demonstrations, smoothing_window);
    check_cycle_positions(joint_demos, joints->dir / "joint_demonstrations.csv", T, cycle_dir);
    joint_points.reserve(joint_demos.size());
    for (const auto& d : joint_demos) joint_points.push_back(sensor_joint_example(d));
  } else {
    joint_points = sensor_joint_examples_from_feet(kinematics, cycle.cycle, points);
  }
  const SensorJointModel sensor_joint = fit_sensor_joint_model(joint_points);

  nlohmann::ordered_json extra;
  extra["smoothing_window"] = smoothing_window;
  if (smoothing_window != demo_window) extra["demonstrations_smoothing_window"] = demo_window;
  // How fast the teacher's corrections moved, for closed-loop-limited.
  const double speed = median_correction_speed_mm_per_s(demo.demonstrations);
  extra["median_correction_speed_mm_per_s"] =
      std::isfinite(speed) ? nlohmann::json(speed) : nlohmann::json(nullptr);
  extra["cycle_dir"] = std::filesystem::absolute(cycle_dir).lexically_normal().string();
  extra["demos"] = std::filesystem::absolute(demo_dir).lexically_normal().string();
  extra["selection"] = spec.select ? to_json(spec.selection) : nlohmann::json("none (--keep-all)");
  extra["selection_counts"] = chosen.report.to_json();
  extra["sensor_joint"] = "sensor_joint.json";
  extra["sensor_joint_from"] =
      joints ? "joint demonstrations " +
                   std::filesystem::absolute(joints->dir).lexically_normal().string()
             : std::string("the foot demonstrations through FK/IK");
  save_policy_directory(out_dir, policy, extra,
                        {{"sensor_joint.json", to_json(sensor_joint).dump(2) + "\n"}});
  TrainOutcome out;
  out.selection = chosen.report;
  out.T = T;
  out.regularised = policy.regularised();
  out.sensor_joint_points = joint_points.size();
  return out;
}

}  // namespace gaitcoach::controller
