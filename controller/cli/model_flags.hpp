#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"
#include "robot/model.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach::cli {

// --urdf, --package-path, --collision: which robot model a simulating command loads.
std::vector<FlagSpec> model_flags();
RobotModel load_model(const Args& args);

// --seed, --physics-dt, --control-dt, --no-noise, --uncertainty: the simulation's configuration.
std::vector<FlagSpec> sim_flags();
SimConfig sim_config(const Args& args);

// The simulator's settings as every output records them beside its results: "physics",
// "physics_dt_s", "control_dt_s", "servo_damping", "solver_iterations".
nlohmann::json simulator_settings(const SimConfig& config);
// Adds to a configuration hash's canonical JSON the settings that differ from their defaults
// (the engine, the servo damping, the solver's iterations; the steps are in every hash
// already), so that a run at the defaults keeps the hash it had before each could be chosen.
void add_non_default_settings(nlohmann::ordered_json& canonical, const SimConfig& config);
// The reader of simulator_settings: sets `config` to the settings an output recorded. A file
// written before a setting was recorded ran at its default then (Bullet, the explicit damping);
// steps and solver iterations it lacks are left as they are. Throws InputError naming `where`
// for an engine or damping that is not a name it knows.
void apply_recorded_settings(SimConfig& config, const nlohmann::json& recorded,
                             const std::string& where);

template <typename T>
void append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

}  // namespace gaitcoach::cli
