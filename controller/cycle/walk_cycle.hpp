#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/uses.hpp"
#include "robot/joints.hpp"

namespace gaitcoach::controller {

// A walk cycle wc_j(t), t in [0, T): the joint commands of one cycle of walking, played back in
// a loop. Every joint is present; the papers' 12 Joints vary over the cycle, the others hold
// their mean.
struct WalkCycle {
  double timestep_s = 0.02;                  // the control period the cycle was captured at
  std::vector<JointArray<double>> commands;  // T entries

  int T() const { return static_cast<int>(commands.size()); }
  const JointArray<double>& at(int t) const;  // t taken mod T
  double duration_s() const { return timestep_s * T(); }
};

// μ_s(t), σ_s(t): a normal distribution of each sensor at each timestep of the cycle, fitted on
// stable walking.
struct SensorModel {
  std::vector<std::array<double, kSensorChannelCount>> mean;
  std::vector<std::array<double, kSensorChannelCount>> sigma;
  int T() const { return static_cast<int>(mean.size()); }
};

// The same model of the readings smoothed by a running mean over `window` control cycles, as
// Algorithm 1 smooths them: the anomaly gate of a policy that smooths S over that window compares
// it with this model.
struct SmoothedSensorModel {
  int window = 1;
  SensorModel model;
};

// A cycle directory, the unit every command after capture takes:
//   walk_cycle.csv    t, <Joint>_rad for every joint
//   sensor_model.csv  t, mean_<channel>, sigma_<channel> for every sensor channel
//   cycle.json        T, timestep_s, source engine and parameters, cycles averaged, trials;
//                     "smoothed_sensor_model": {"file", "window"} when there is one, and
//                     "smoothed_sensor_models": [{"file", "window"}, ...] for other windows;
//                     "refitted_sensor_models": {"file", "smoothed": [{"file", "window"}]}
//   smoothed_sensor_model.csv  (optional) the same columns, of the smoothed readings
//   smoothed_sensor_model_w<W>.csv, refitted_sensor_model.csv,
//   refitted_smoothed_sensor_model_w<W>.csv  (optional) the other models
struct CycleDirectory {
  WalkCycle cycle;
  // The initial sensory model (phase 1's capture), the papers' gate model.
  SensorModel sensors;
  std::optional<SmoothedSensorModel> smoothed;
  std::vector<SmoothedSensorModel> other_smoothed;  // of other windows, for tune's choice
  // Not the papers' (docs/deviations.md, "The gate's model"): the models refitted on the walk
  // this cycle makes, after advice changed it; the gate uses them with --refitted-gate.
  std::optional<SensorModel> refitted_sensors;
  std::vector<SmoothedSensorModel> refitted_smoothed;
  nlohmann::json info = nlohmann::json::object();

  // The model of readings smoothed over `window` control cycles (refitted or initial), or
  // nullptr when the directory has none of that window.
  const SensorModel* smoothed_model(int window, bool refitted = false) const;
};

// Writes into a temporary directory beside `dir` and renames it into place; an existing cycle
// directory is replaced only once the new one is complete.
void save_cycle_directory(const std::filesystem::path& dir, const CycleDirectory& cycle);
// Throws InputError naming the file, line and column for a missing or truncated file, a wrong
// or missing column, a non-number or NaN, or files that disagree on T.
CycleDirectory load_cycle_directory(const std::filesystem::path& dir);

std::string cycle_joint_column(Joint j);  // "LHipRoll_rad"

}  // namespace gaitcoach::controller
