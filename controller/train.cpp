#include "controller/train.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "controller/lwr_policy.hpp"
#include "controller/policy_factory.hpp"
#include "controller/sensor_joint_policy.hpp"
#include "robot/error.hpp"

namespace gaitcoach {

TrainOutcome train_policy(const DemoDirectory& demo, const std::filesystem::path& demo_dir,
                          const CycleDirectory& cycle, const std::filesystem::path& cycle_dir,
                          const NaoKinematics& kinematics, const TrainSpec& spec,
                          const std::filesystem::path& out_dir) {
  const int T = cycle.cycle.T();
  // Algorithm 1 must smooth S as the demonstrations did: the policy carries the window.
  const int smoothing_window = demonstration_smoothing_window(demo, demo_dir);
  for (std::size_t i = 0; i < demo.demonstrations.size(); ++i) {
    if (demo.demonstrations.points[i].t >= T) {
      throw InputError((demo_dir / "demonstrations.csv").string() + ":" + std::to_string(i + 2) +
                       ": column 't': " + std::to_string(demo.demonstrations.points[i].t) +
                       " is outside the walk cycle of " + cycle_dir.string() +
                       " (T = " + std::to_string(T) + ")");
    }
  }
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
  const SensorJointModel sensor_joint = fit_sensor_joint_model(
      joint_demonstrations_from_feet(kinematics, cycle.cycle, demo.demonstrations));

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
  save_policy_directory(out_dir, policy, extra,
                        {{"sensor_joint.json", to_json(sensor_joint).dump(2) + "\n"}});
  TrainOutcome out;
  out.selection = chosen.report;
  out.T = T;
  out.regularised = policy.regularised();
  return out;
}

}  // namespace gaitcoach
