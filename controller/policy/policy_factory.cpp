#include "controller/policy/policy_factory.hpp"

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/playback/playback.hpp"
#include "controller/policy/closed_loop.hpp"
#include "controller/policy/correction_function.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {

const std::vector<std::string>& policy_names() {
  static const std::vector<std::string> names{
      "open-loop",           "advised",           "closed-loop", "sensor-joint", "hand-tuned",
      "closed-loop-limited", "closed-loop-linear"};
  return names;
}

const SensorModel& gate_model(const CycleDirectory& cycle, int smoothing_window,
                              const std::string& who_smooths) {
  if (cycle.smoothed && cycle.smoothed->window == smoothing_window) return cycle.smoothed->model;
  // A few control cycles of smoothing barely change the readings: the cycle's own model serves.
  if (smoothing_window <= SensorSmoother::kDefaultWindow) return cycle.sensors;
  throw InputError(
      who_smooths + " S over " + std::to_string(smoothing_window) +
      " control cycles, but the cycle directory has no sensor model of readings smoothed so " +
      (cycle.smoothed
           ? "(its smoothed model is over " + std::to_string(cycle.smoothed->window) + ")"
           : "(only of the unsmoothed readings)") +
      ": capture the cycle with --smoothing " + std::to_string(smoothing_window) +
      " (the pipeline's cycles have one), or record the demonstrations with --smoothing " +
      std::to_string(SensorSmoother::kDefaultWindow));
}

void add_to_config(nlohmann::ordered_json& config, const PolicyOptions& options) {
  if (options.gate_K) config["gate_k"] = *options.gate_K;
  if (options.max_correction_rate_mm_per_s) {
    config["correction_rate_mm_per_s"] = *options.max_correction_rate_mm_per_s;
  }
  if (options.correction_interval) config["correction_interval"] = *options.correction_interval;
}

std::unique_ptr<WalkPolicy> make_policy(const std::string& name, const CycleDirectory& cycle,
                                        const std::optional<std::filesystem::path>& policy_dir,
                                        const PolicyOptions& tuning) {
  const bool gated =
      name == "closed-loop" || name == "closed-loop-limited" || name == "closed-loop-linear";
  const bool learned = gated || name == "sensor-joint";
  if (tuning.gate_K && !gated) {
    throw InputError("--gate-k: the policy " + name +
                     " has no anomaly gate (the closed-loop policies have)");
  }
  if (tuning.max_correction_rate_mm_per_s && !gated) {
    throw InputError("--correction-rate: the policy " + name +
                     " does not correct the feet (the closed-loop policies do)");
  }
  if (tuning.correction_interval && name != "sensor-joint") {
    throw InputError("--correction-interval: the policy " + name +
                     " has no correction interval (the sensor-joint policy has)");
  }
  if (learned && !policy_dir) {
    throw InputError("--policy " + name + " needs --policy-dir POLICY_DIR (from gaitcoach train)");
  }
  if (!learned && policy_dir) throw InputError("--policy " + name + " takes no policy directory");
  if (name == "open-loop" || name == "advised") {
    // The advised walk is open-loop playback of a cycle the advice operators have changed.
    return std::make_unique<OpenLoopPolicy>(cycle.cycle, name);
  }
  if (gated) {
    // Algorithm 1: the LWR correction policy, gated on the cycle's own sensor model.
    auto lwr = std::make_shared<const LwrPolicy>(load_policy_directory(*policy_dir));
    std::shared_ptr<const CorrectionFunction> correction = lwr;
    // Not the papers': the same demonstrations, a local line in place of the kernel average.
    if (name == "closed-loop-linear") correction = std::make_shared<const LinearLwrCorrection>(lwr);
    if (lwr->T() != cycle.cycle.T()) {
      // Trained on another cycle (the transfer experiment): asked at the same fraction of the
      // period.
      correction =
          std::make_shared<const RescaledCorrection>(correction, lwr->T(), cycle.cycle.T());
    }
    ClosedLoopOptions options;
    options.smoothing_window = policy_smoothing_window(*policy_dir);
    if (tuning.gate_K) options.K = *tuning.gate_K;
    if (name == "closed-loop-limited") {
      // Not the papers': the correction changes no faster than the teacher's corrections
      // typically moved while demonstrating.
      options.max_correction_rate_mm_per_s = policy_correction_speed_mm_per_s(*policy_dir);
    }
    if (tuning.max_correction_rate_mm_per_s) {
      options.max_correction_rate_mm_per_s = *tuning.max_correction_rate_mm_per_s;
    }
    return std::make_unique<ClosedLoopPolicy>(
        cycle.cycle, gate_model(cycle, options.smoothing_window), correction, options, name);
  }
  if (name == "sensor-joint") {
    SensorJointOptions options;
    options.smoothing_window = policy_smoothing_window(*policy_dir);
    if (tuning.correction_interval) options.correction_interval = *tuning.correction_interval;
    return std::make_unique<SensorJointPolicy>(
        cycle.cycle, load_sensor_joint_model(*policy_dir / "sensor_joint.json"), options);
  }
  if (name == "hand-tuned") {
    return std::make_unique<HandTunedPolicy>(cycle.cycle,
                                             centred_on(HandTunedGains{}, cycle.sensors));
  }
  std::string list;
  for (const auto& n : policy_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown policy '" + name + "' (expected one of " + list + ")");
}

}  // namespace gaitcoach::controller
