#include "controller/cli/policy_flags.hpp"

#include <cmath>

#include "controller/cli/uses.hpp"
#include "controller/evaluation/tune.hpp"
#include "robot/error.hpp"

namespace gaitcoach::cli {

std::vector<FlagSpec> policy_addition_flags() {
  return {
      {"correction-start", "",
       "closed-loop, sensor-joint, hand-tuned: correct only once the running mean of S holds "
       "readings of the full cycle alone (CorrectionStart; the papers correct from the first "
       "cycle after the start-up blend)",
       ""},
      {"refitted-gate", "",
       "closed-loop: gate on the sensor model refitted on the advised walk (the cycle's "
       "refitted_sensor_model) instead of phase 1's initial sensory model",
       ""},
      {"sigma-floor", "SIGMA",
       "closed-loop: take sigma_s(t) as at least SIGMA (m/s^2) in the gate; 0.02 is the "
       "simulated accelerometer's noise (the papers have no floor)",
       ""},
      {"local-model", "MODEL",
       "closed-loop: average (the papers' kernel-weighted average) or linear (locally weighted "
       "linear regression with the same weights)",
       "average"},
      {"kernel", "KERNEL",
       "closed-loop: exp-mahalanobis (the papers' d_i = exp(-Mahalanobis distance)) or gaussian "
       "(d_i = exp(-m^2 / 2 h^2), with --bandwidth h)",
       "exp-mahalanobis"},
      {"bandwidth", "H",
       "closed-loop with --kernel gaussian: the bandwidth in Mahalanobis units (chosen by tune)",
       ""},
      {"hand-tuned-joints", "JOINTS",
       "hand-tuned: hips (the AAMAS paper's: hip roll and hip pitch on both sides) or eight "
       "(also both ankles' roll and pitch)",
       "hips"},
      {"set", "NAME=VALUE",
       "set a parameter by the name gaitcoach tune gives it (K, smoothing_window, sigma_floor, "
       "correction_rate_mm_per_s, bandwidth, correction_interval, a_roll, b_roll_rad, a_pitch, "
       "b_pitch_rad)",
       "", true},
  };
}

void read_policy_additions(const Args& args, const std::string& policy, PolicyOptions& o) {
  if (args.has("correction-start")) o.correction_start = true;
  if (args.has("refitted-gate")) o.refitted_gate = true;
  if (args.has("sigma-floor")) {
    const double floor = args.number("sigma-floor");
    if (!(floor >= 0) || !std::isfinite(floor)) {
      throw InputError("--sigma-floor must be 0 or more (m/s^2), got " + args.str("sigma-floor"));
    }
    o.sigma_floor = floor;
  }
  if (args.has("local-model")) {
    o.linear_local_model = args.choice("local-model", {"average", "linear"}) == "linear";
  }
  const bool gaussian =
      args.has("kernel") && args.choice("kernel", {"exp-mahalanobis", "gaussian"}) == "gaussian";
  if (args.has("bandwidth") && !gaussian) {
    throw InputError("--bandwidth is the Gaussian kernel's: give --kernel gaussian with it");
  }
  if (gaussian) {
    if (!args.has("bandwidth")) {
      throw InputError(
          "--kernel gaussian needs --bandwidth H (gaitcoach tune --param bandwidth=...)");
    }
    o.gaussian_bandwidth = args.positive("bandwidth");
  }
  if (args.has("hand-tuned-joints")) {
    o.hand_tuned.eight_joints = args.choice("hand-tuned-joints", {"hips", "eight"}) == "eight";
  }
  for (const auto& [name, value] : args.named_numbers("set")) {
    set_parameter(o, policy, name, value);
  }
}

}  // namespace gaitcoach::cli
