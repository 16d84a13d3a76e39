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

}  // namespace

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
  const int smoothing_window = demonstration_smoothing_window(demo, demo_dir);
  check_cycle_positions(demo.demonstrations.points, demo_dir / "demonstrations.csv", T, cycle_dir);
  Selection chosen;
  if (spec.select) {
    // The deviation of S from the stable walk is judged as the gate will judge it: against the
    // stable walk's readings smoothed as S was.
    const SensorModel& stable = gate_model(
        cycle, smoothing_window, (demo_dir / "demo.json").string() + ": the demonstrations smooth");
    chosen =
        select_good_examples(demo.demonstrations, stable, cycle.cycle.timestep_s, spec.selection);
  } else {
    chosen.kept = demo.demonstrations;
    chosen.report.total = chosen.report.kept = demo.demonstrations.size();
  }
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
    if (window != smoothing_window) {
      throw InputError(info + ": S smoothed over " + std::to_string(window) +
                       " control cycles, but the foot demonstrations in " + demo_dir.string() +
                       " over " + std::to_string(smoothing_window) +
                       "; the policy smooths as both did, so they must agree");
    }
    const auto& points = joints->demo.joint_demonstrations;
    check_cycle_positions(points, joints->dir / "joint_demonstrations.csv", T, cycle_dir);
    joint_points.reserve(points.size());
    for (const auto& d : points) joint_points.push_back(sensor_joint_example(d));
  } else {
    joint_points = sensor_joint_examples_from_feet(kinematics, cycle.cycle, demo.demonstrations);
  }
  const SensorJointModel sensor_joint = fit_sensor_joint_model(joint_points);

  nlohmann::ordered_json extra;
  extra["smoothing_window"] = smoothing_window;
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
