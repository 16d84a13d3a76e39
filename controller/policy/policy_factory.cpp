#include "controller/policy/policy_factory.hpp"

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/playback/playback.hpp"
#include "controller/policy/closed_loop.hpp"
#include "controller/policy/correction_function.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "controller/policy/train.hpp"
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
                              const std::string& who_smooths, bool refitted) {
  if (refitted && !cycle.refitted_sensors) {
    throw InputError(
        "--refitted-gate: the cycle directory has no refitted sensor model "
        "(refitted_sensor_models in cycle.json; the pipeline's advised cycle has one)");
  }
  if (const SensorModel* m = cycle.smoothed_model(smoothing_window, refitted)) return *m;
  // A few control cycles of smoothing barely change the readings: the cycle's own model serves.
  if (smoothing_window <= SensorSmoother::kDefaultWindow) {
    return refitted ? *cycle.refitted_sensors : cycle.sensors;
  }
  throw InputError(
      who_smooths + " S over " + std::to_string(smoothing_window) + " control cycles, but the " +
      "cycle directory has no " + (refitted ? "refitted " : "") +
      "sensor model of readings smoothed so " +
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
  if (options.smoothing_window) config["smoothing_window"] = *options.smoothing_window;
  if (options.correction_start) config["correction_start"] = true;
  if (options.refitted_gate) config["refitted_gate"] = true;
  if (options.sigma_floor) config["sigma_floor"] = *options.sigma_floor;
  if (options.linear_local_model) config["linear_local_model"] = true;
  if (options.gaussian_bandwidth) config["gaussian_bandwidth"] = *options.gaussian_bandwidth;
  const HandTunedChoice& h = options.hand_tuned;
  if (h.a_roll) config["a_roll"] = *h.a_roll;
  if (h.b_roll_rad) config["b_roll_rad"] = *h.b_roll_rad;
  if (h.a_pitch) config["a_pitch"] = *h.a_pitch;
  if (h.b_pitch_rad) config["b_pitch_rad"] = *h.b_pitch_rad;
  if (h.eight_joints) config["hand_tuned_joints"] = "eight";
}

namespace {

// A policy as make_policy built it, with what it was built from added to its description: the
// additions decided here rather than in the policy (the gate's model, the local model, the
// kernel, the selection the policy was trained with).
class DescribedPolicy : public WalkPolicy {
 public:
  DescribedPolicy(std::unique_ptr<WalkPolicy> inner, nlohmann::ordered_json extra)
      : inner_(std::move(inner)), extra_(std::move(extra)) {}
  std::string name() const override { return inner_->name(); }
  std::unique_ptr<CycleController> start(double cycle_s) const override {
    return inner_->start(cycle_s);
  }
  nlohmann::json describe() const override {
    nlohmann::ordered_json j = inner_->describe();
    for (const auto& [key, value] : extra_.items()) {
      if (key == "additions" && j.contains("additions")) {
        for (const auto& [name, on] : value.items()) j["additions"][name] = on;
      } else {
        j[key] = value;
      }
    }
    return j;
  }

 private:
  std::unique_ptr<WalkPolicy> inner_;
  nlohmann::ordered_json extra_;
};

void refuse(bool given, bool applies, const std::string& flag, const std::string& name,
            const std::string& which) {
  if (given && !applies) {
    throw InputError(flag + ": the policy " + name + " does not take it (" + which + " do)");
  }
}

// The selection rule a policy directory was trained with, as policy.json records it.
std::string trained_selection(const nlohmann::json& info) {
  const auto it = info.find("selection");
  if (it == info.end()) return "points";  // before the rule was recorded there was one rule
  if (it->is_string()) return "none";     // --keep-all
  return it->is_object() ? it->value("rule", std::string("points")) : std::string("points");
}

}  // namespace

std::unique_ptr<WalkPolicy> make_policy(const std::string& name, const CycleDirectory& cycle,
                                        const std::optional<std::filesystem::path>& policy_dir,
                                        const PolicyOptions& tuning) {
  const bool gated =
      name == "closed-loop" || name == "closed-loop-limited" || name == "closed-loop-linear";
  const bool learned = gated || name == "sensor-joint";
  const bool hand_tuned = name == "hand-tuned";
  const std::string loops = "the closed-loop policies";
  refuse(tuning.gate_K.has_value(), gated, "--gate-k", name, loops);
  refuse(tuning.max_correction_rate_mm_per_s.has_value(), gated, "--correction-rate", name, loops);
  refuse(tuning.correction_interval.has_value(), name == "sensor-joint", "--correction-interval",
         name, "sensor-joint");
  refuse(tuning.smoothing_window.has_value(), gated, "smoothing_window", name, loops);
  refuse(tuning.correction_start, gated || name == "sensor-joint" || hand_tuned,
         "--correction-start", name, "the closed loops, sensor-joint and hand-tuned");
  refuse(tuning.refitted_gate, gated, "--refitted-gate", name, loops);
  refuse(tuning.sigma_floor.has_value(), gated, "--sigma-floor", name, loops);
  refuse(tuning.linear_local_model, gated, "--local-model linear", name, loops);
  refuse(tuning.gaussian_bandwidth.has_value(), gated, "--kernel gaussian", name, loops);
  const HandTunedChoice& h = tuning.hand_tuned;
  refuse(h.a_roll || h.b_roll_rad || h.a_pitch || h.b_pitch_rad || h.eight_joints, hand_tuned,
         "the hand-tuned gains (a_roll, b_roll_rad, a_pitch, b_pitch_rad, --hand-tuned-joints)",
         name, "hand-tuned");
  if (learned && !policy_dir) {
    throw InputError("--policy " + name + " needs --policy-dir POLICY_DIR (from gaitcoach train)");
  }
  if (!learned && policy_dir) throw InputError("--policy " + name + " takes no policy directory");
  if (name == "open-loop" || name == "advised") {
    // The advised walk is open-loop playback of a cycle the advice operators have changed.
    return std::make_unique<OpenLoopPolicy>(cycle.cycle, name);
  }
  if (gated) {
    // Algorithm 1: the LWR correction policy, gated on the cycle's sensor model.
    const LwrKernel kernel{tuning.gaussian_bandwidth.value_or(0.0)};
    const int trained_window = policy_smoothing_window(*policy_dir);
    const int window = tuning.smoothing_window.value_or(trained_window);
    auto lwr = std::make_shared<const LwrPolicy>(
        window == trained_window ? load_policy_directory(*policy_dir, kernel)
                                 : refit_lwr_policy(*policy_dir, window, kernel));
    std::shared_ptr<const CorrectionFunction> correction = lwr;
    const bool linear = tuning.linear_local_model || name == "closed-loop-linear";
    if (linear) correction = std::make_shared<const LinearLwrCorrection>(lwr);
    if (lwr->T() != cycle.cycle.T()) {
      // Trained on another cycle (the transfer experiment): asked at the same fraction of the
      // period.
      correction =
          std::make_shared<const RescaledCorrection>(correction, lwr->T(), cycle.cycle.T());
    }
    ClosedLoopOptions options;
    options.smoothing_window = window;
    if (tuning.gate_K) options.K = *tuning.gate_K;
    if (tuning.sigma_floor) options.sigma_floor = *tuning.sigma_floor;
    options.correction_start = tuning.correction_start;
    if (name == "closed-loop-limited") {
      // The rate limit at the teacher's median correction speed (docs/deviations.md).
      options.max_correction_rate_mm_per_s = policy_correction_speed_mm_per_s(*policy_dir);
    }
    if (tuning.max_correction_rate_mm_per_s) {
      options.max_correction_rate_mm_per_s = *tuning.max_correction_rate_mm_per_s;
    }
    const SensorModel& model =
        gate_model(cycle, window, "the policy smooths", tuning.refitted_gate);
    nlohmann::ordered_json extra;
    extra["gate_model"] = tuning.refitted_gate ? "refitted on the advised walk"
                                               : "the initial sensory model (phase 1)";
    extra["local_model"] = linear ? "linear" : "kernel average";
    extra["kernel"] = kernel.name();
    if (kernel.gaussian()) extra["bandwidth"] = kernel.gaussian_bandwidth;
    const std::string selection = trained_selection(load_policy_info(*policy_dir));
    extra["selection"] = selection;
    if (window != trained_window) extra["refitted_at_smoothing_window"] = window;
    extra["additions"] = {
        {"refitted_gate", tuning.refitted_gate},
        {"point_selection", selection == "points"},
        {"linear_local_model", linear},
        {"gaussian_kernel", kernel.gaussian() ? nlohmann::ordered_json(kernel.gaussian_bandwidth)
                                              : nlohmann::ordered_json(false)}};
    return std::make_unique<DescribedPolicy>(
        std::make_unique<ClosedLoopPolicy>(cycle.cycle, model, correction, options, name),
        std::move(extra));
  }
  if (name == "sensor-joint") {
    SensorJointOptions options;
    options.smoothing_window = policy_smoothing_window(*policy_dir);
    options.correction_start = tuning.correction_start;
    if (tuning.correction_interval) options.correction_interval = *tuning.correction_interval;
    return std::make_unique<SensorJointPolicy>(
        cycle.cycle, load_sensor_joint_model(*policy_dir / "sensor_joint.json"), options);
  }
  if (hand_tuned) {
    HandTunedGains gains;
    gains.eight_joints = h.eight_joints;
    if (h.a_roll) gains.hip_roll.a = *h.a_roll;
    if (h.a_pitch) gains.hip_pitch.a = *h.a_pitch;
    gains = centred_on(gains, cycle.sensors);
    if (h.b_roll_rad) gains.hip_roll.b_rad = *h.b_roll_rad;
    if (h.b_pitch_rad) gains.hip_pitch.b_rad = *h.b_pitch_rad;
    HandTunedOptions options;
    options.correction_start = tuning.correction_start;
    return std::make_unique<HandTunedPolicy>(cycle.cycle, gains, options);
  }
  std::string list;
  for (const auto& n : policy_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown policy '" + name + "' (expected one of " + list + ")");
}

}  // namespace gaitcoach::controller
