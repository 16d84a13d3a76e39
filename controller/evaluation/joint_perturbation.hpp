#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "controller/uses.hpp"
#include "robot/joints.hpp"

namespace gaitcoach::controller {

// One joint command changed once, to probe how far a small disturbance carries: on the first
// control cycle whose time is at or after time_s, the command written for `joint` gets
// delta_rad added, for that cycle only.
struct JointPerturbation {
  Joint joint = LHipPitch;
  double delta_rad = 0.0;
  double time_s = 0.0;
};

// "JOINT:DELTA_RAD@TIME_S", e.g. "LHipPitch:0.05@1.0", as `evaluate --perturb` takes it. JOINT is
// a name of the joint table (robot/joints.hpp) other than RHipYawPitch, which follows
// LHipYawPitch and is never commanded on its own. Throws InputError naming --perturb and the
// text for a missing part, an unknown joint, a delta that is not a finite number or a time that
// is not a finite number >= 0.
JointPerturbation parse_joint_perturbation(const std::string& text);

// {"joint", "delta_rad", "time_s"}.
nlohmann::ordered_json to_json(const JointPerturbation& perturbation);

}  // namespace gaitcoach::controller
