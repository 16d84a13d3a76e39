#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "controller/policy/policy_factory.hpp"
#include "controller/uses.hpp"

namespace gaitcoach::controller {

// One cell of the nightly matrix: a cycle, a policy and the evaluation it gets.
struct ScenarioCell {
  std::string name;                  // letters, digits, '.', '_', '-': it names files
  std::filesystem::path cycle;       // a cycle directory, resolved against the scenario file
  std::string policy = "open-loop";  // one of policy_names()
  std::optional<std::filesystem::path> policy_dir;  // resolved; learned policies only
  // "none", "default", or an uncertainty JSON file resolved against the scenario file.
  std::string uncertainty = "default";
  int trials = 30;
  double course_m = 11.3;
  std::uint64_t seed = 1;
  // The physics engine the cell's trials run on: "bullet" or "mujoco" (sim::physics_name's
  // names; the simulation itself is the command line's to build).
  std::string physics = "bullet";
  // evaluate's --gate-k, --correction-rate and --correction-interval: gate_k,
  // correction_rate_mm_per_s, correction_interval (make_policy refuses them for a policy they
  // do not fit).
  PolicyOptions options;
};

// A scenario file (YAML; JSON is YAML too):
//   cells:
//     - name: zmp-open-loop
//       cycle: ../runs/pipeline/cycles/zmp
//       policy: open-loop
//       policy_dir: null
//       uncertainty: default
//       trials: 30
//       course_m: 11.3
//       seed: 1
//       physics: bullet               # or mujoco
//       correction_interval: 5        # optional, as are gate_k and correction_rate_mm_per_s
// name and cycle are required; the other fields default as in ScenarioCell.
struct Scenario {
  std::filesystem::path file;
  std::string name;  // the file's name, e.g. "nightly-scenarios.yaml": the history's scenario
  std::vector<ScenarioCell> cells;
};

// Throws InputError naming the file, the line, the cell and the field for: a file that cannot
// be read or is not YAML, an unknown or repeated field, a missing required field, a value of
// the wrong type or out of range, a repeated cell name, an unknown policy, a cycle, policy or
// uncertainty path that does not exist.
Scenario load_scenario(const std::filesystem::path& file);
// The same from text; `file` names the source in errors and anchors relative paths.
Scenario parse_scenario(const std::string& text, const std::filesystem::path& file);

}  // namespace gaitcoach::controller
