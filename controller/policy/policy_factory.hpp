#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "controller/cycle/policy.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Names the evaluation accepts for --policy, in the papers' words.
const std::vector<std::string>& policy_names();

// The sensor model the anomaly gate of a policy smoothing S over `smoothing_window` control
// cycles compares with: the cycle's smoothed model of that window, or for a window of up to
// SensorSmoother::kDefaultWindow without one the cycle's own. The initial sensory model (phase
// 1's), or with `refitted` the models refitted on the advised walk (docs/deviations.md, "The
// gate's model"). Throws InputError when the cycle has neither, its message starting with
// `who_smooths` (e.g. "the demonstrations smooth").
const SensorModel& gate_model(const CycleDirectory& cycle, int smoothing_window,
                              const std::string& who_smooths = "the policy smooths",
                              bool refitted = false);

// The hand-tuned loop's A and B (HandTunedGains); nullopt: A as HandTunedGains{}, B centring C
// on the stable walk's mean torso angles.
struct HandTunedChoice {
  std::optional<double> a_roll;  // rad of hip roll per rad of AngleX
  std::optional<double> b_roll_rad;
  std::optional<double> a_pitch;  // rad of hip pitch per rad of AngleY
  std::optional<double> b_pitch_rad;
  bool eight_joints = false;  // not the paper's: the ankles too
};

// What a caller may change of a policy beyond its name and directory.
struct PolicyOptions {
  // K of the closed-loop policies' anomaly gate, mu_s(t) +- K sigma_s(t); nullopt: the papers'
  // K = 3. Refused for a policy without the gate.
  std::optional<double> gate_K;
  // The fastest the applied correction may change (mm/s per foot axis; ClosedLoopOptions::
  // max_correction_rate_mm_per_s, 0: Algorithm 1's jumps); nullopt: the policy's own (for
  // closed-loop-limited the teacher's median speed, policy_correction_speed_mm_per_s; none for
  // the others). Refused for a policy without the gate.
  std::optional<double> max_correction_rate_mm_per_s;
  // The AAMAS policy's correction interval: joint corrections every this many timesteps of the
  // cycle, none between (SensorJointOptions::correction_interval); nullopt: every timestep.
  // Refused for a policy other than sensor-joint.
  std::optional<int> correction_interval;
  // S smoothed over this many control cycles, the closed loop refitted on its demonstrations
  // re-smoothed so (refit_lwr_policy); nullopt: the policy's own window.
  std::optional<int> smoothing_window;

  // gaitcoach's additions to the papers' policies (docs/deviations.md), each off unless set;
  // each refused for a policy it does not apply to.
  bool correction_start = false;             // closed loops, sensor-joint, hand-tuned
  bool refitted_gate = false;                // closed loops
  std::optional<double> sigma_floor;         // closed loops, m/s^2
  bool linear_local_model = false;           // closed loops (closed-loop-linear: always)
  std::optional<double> gaussian_bandwidth;  // closed loops: the Gaussian kernel
  HandTunedChoice hand_tuned;                // hand-tuned
};

// Adds the options that are given to a run's configuration, as its hash records them (gate_k,
// correction_rate_mm_per_s, correction_interval, and each addition that is on); none that is
// not given, so that a configuration of before an option existed keeps its hash.
void add_to_config(nlohmann::ordered_json& config, const PolicyOptions& options);

// Builds a policy by name over a cycle directory. Policies that were learned (the closed-loop
// ones, sensor-joint) load POLICY_DIR; the others refuse one. A closed-loop policy trained on a
// cycle of another length (another engine's) is asked at the same fraction of the period
// (RescaledCorrection), gated on this cycle's sensor model (gate_model: S smoothed as the
// demonstrations were, policy.json's smoothing_window). Throws InputError for an unknown name,
// a missing or unexpected policy directory.
std::unique_ptr<WalkPolicy> make_policy(const std::string& name, const CycleDirectory& cycle,
                                        const std::optional<std::filesystem::path>& policy_dir,
                                        const PolicyOptions& options = {});

}  // namespace gaitcoach::controller
