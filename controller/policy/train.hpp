#pragma once

#include <filesystem>
#include <optional>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::controller {

// Phase 3's learning step, what `gaitcoach train` runs: select the good demonstration points
// (select_good_examples, against the sensor model of the cycle the demonstrations were recorded
// on), fit the LWR correction policy on them, and fit the AAMAS paper's sensor-joint model on
// every point in joint space (a neutral handle is a correction of zero there): the joint
// demonstrations' when given, else the foot ones' through FK/IK. Writes POLICY_DIR
// (lwr_policy.hpp) with policy.json, demonstrations.csv and sensor_joint.json.
struct TrainSpec {
  SelectionOptions selection;
  bool select = true;  // false: fit the LWR policy on every point
  // S smoothed again over this many control cycles from the demonstrations' raw readings, both
  // the foot and the joint ones (resmoothed); nullopt: as the demonstrations smoothed it.
  std::optional<int> smoothing_window;
};

struct TrainOutcome {
  SelectionReport selection;
  int T = 0;
  bool regularised = false;  // the LWR metric needed regularising
  std::size_t sensor_joint_points = 0;
};

// Demonstrations through the AAMAS paper's interface (hip joint offsets), to fit the sensor-joint
// model on instead of the foot demonstrations' FK/IK bridge.
struct JointDemoSource {
  DemoDirectory demo;
  std::filesystem::path dir;
};

// The LWR policy of POLICY_DIR fitted again on the demonstrations it was trained from
// (policy.json's demos and cycle_dir), their S smoothed over `smoothing_window` and selected by
// the rule it was trained with, against the cycle's model of that window: what `train --smoothing
// W` would fit, without writing it, for `tune --param smoothing_window=...`. Throws InputError
// for a policy.json without its sources, demonstrations without raw readings, a cycle without a
// model of that window, and every error of the selection and the fit.
LwrPolicy refit_lwr_policy(const std::filesystem::path& policy_dir, int smoothing_window,
                           LwrKernel kernel = {});

// Throws InputError for demonstrations of the wrong interface (feet for `demo`, joints for
// `joints`), a demonstration at a cycle position outside the cycle, joint demonstrations whose
// S was smoothed over another window than the foot ones', and every error of the selection, the
// fit and the writer; `out_dir` is replaced only once complete.
TrainOutcome train_policy(const DemoDirectory& demo, const std::filesystem::path& demo_dir,
                          const CycleDirectory& cycle, const std::filesystem::path& cycle_dir,
                          const NaoKinematics& kinematics, const TrainSpec& spec,
                          const std::filesystem::path& out_dir,
                          const std::optional<JointDemoSource>& joints = std::nullopt);

}  // namespace gaitcoach::controller
