// Scenario files as a user writes them: the issue's YAML, the same in JSON, and every mistake
// named by file, line, cell and field.
#include "controller/regress/scenario.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "robot/error.hpp"
#include "sim/sim_config.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Tree {
  fs::path root;
  fs::path file;  // root/matrix/nightly.yaml
};

// root/matrix/ holds the scenario file; root/runs/base/cycles/{zmp,sine} are cycle directories.
Tree tree(const std::string& name) {
  Tree t;
  t.root = testing::temp_dir("scenario-" + name);
  fs::create_directories(t.root / "matrix");
  fs::create_directories(t.root / "runs/base/cycles/zmp");
  fs::create_directories(t.root / "runs/base/cycles/sine");
  fs::create_directories(t.root / "runs/base/policies/closed-loop");
  std::ofstream(t.root / "matrix/calm.json") << "{\"pushes\": {\"enabled\": false}}";
  t.file = t.root / "matrix/nightly.yaml";
  return t;
}

Scenario load(const Tree& t, const std::string& text) {
  std::ofstream(t.file) << text;
  return load_scenario(t.file);
}

std::string scenario_error_of(const Tree& t, const std::string& text) {
  try {
    load(t, text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

const char* kIssueExample = R"(cells:
  - name: zmp-open-loop
    cycle: ../runs/base/cycles/zmp      # a cycle directory
    policy: open-loop
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1
  - name: sine-calm
    cycle: ../runs/base/cycles/sine
    uncertainty: calm.json
    trials: 6
    course_m: 1
    seed: 7
)";

TEST(Scenario, TheIssuesExampleWithPathsRelativeToTheFile) {
  const Tree t = tree("example");
  const Scenario s = load(t, kIssueExample);
  EXPECT_EQ(s.name, "nightly.yaml");
  ASSERT_EQ(s.cells.size(), 2u);
  const ScenarioCell& a = s.cells[0];
  EXPECT_EQ(a.name, "zmp-open-loop");
  EXPECT_TRUE(fs::equivalent(a.cycle, t.root / "runs/base/cycles/zmp")) << a.cycle;
  EXPECT_EQ(a.policy, "open-loop");
  EXPECT_FALSE(a.policy_dir.has_value());
  EXPECT_EQ(a.uncertainty, "default");
  EXPECT_EQ(a.trials, 30);
  EXPECT_DOUBLE_EQ(a.course_m, 11.3);
  EXPECT_EQ(a.seed, 1u);
  const ScenarioCell& b = s.cells[1];
  EXPECT_TRUE(fs::equivalent(b.uncertainty, t.root / "matrix/calm.json")) << b.uncertainty;
  EXPECT_EQ(b.policy, "open-loop");  // the default
  EXPECT_EQ(b.trials, 6);
  EXPECT_DOUBLE_EQ(b.course_m, 1.0);
  EXPECT_EQ(b.seed, 7u);
}

TEST(Scenario, APolicysOptionsAreThoseOfEvaluate) {
  const Tree t = tree("options");
  const Scenario s = load(t, R"(cells:
  - name: gated
    cycle: ../runs/base/cycles/zmp
    policy: closed-loop
    policy_dir: ../runs/base/policies/closed-loop
    gate_k: 2.5
    correction_rate_mm_per_s: 20
  - name: every-fifth
    cycle: ../runs/base/cycles/zmp
    policy: sensor-joint
    policy_dir: ../runs/base/policies/closed-loop
    correction_interval: 5
)");
  ASSERT_EQ(s.cells.size(), 2u);
  EXPECT_EQ(s.cells[0].options.gate_K, 2.5);
  EXPECT_EQ(s.cells[0].options.max_correction_rate_mm_per_s, 20.0);
  EXPECT_FALSE(s.cells[0].options.correction_interval.has_value());
  EXPECT_EQ(s.cells[1].options.correction_interval, 5);
  EXPECT_FALSE(s.cells[1].options.gate_K.has_value());
}

TEST(Scenario, JsonIsAcceptedAndMeansTheSame) {
  const Tree t = tree("json");
  const Scenario yaml = load(t, kIssueExample);
  const Scenario json = load(t, R"({"cells": [
    {"name": "zmp-open-loop", "cycle": "../runs/base/cycles/zmp", "policy": "open-loop",
     "policy_dir": null, "uncertainty": "default", "trials": 30, "course_m": 11.3, "seed": 1},
    {"name": "sine-calm", "cycle": "../runs/base/cycles/sine", "uncertainty": "calm.json",
     "trials": 6, "course_m": 1, "seed": 7}]})");
  ASSERT_EQ(json.cells.size(), yaml.cells.size());
  for (std::size_t i = 0; i < json.cells.size(); ++i) {
    EXPECT_EQ(json.cells[i].name, yaml.cells[i].name);
    EXPECT_EQ(json.cells[i].cycle, yaml.cells[i].cycle);
    EXPECT_EQ(json.cells[i].uncertainty, yaml.cells[i].uncertainty);
    EXPECT_EQ(json.cells[i].trials, yaml.cells[i].trials);
    EXPECT_EQ(json.cells[i].course_m, yaml.cells[i].course_m);
    EXPECT_EQ(json.cells[i].seed, yaml.cells[i].seed);
  }
}

TEST(Scenario, MistakesNameTheFileTheCellTheFieldAndTheLine) {
  const Tree t = tree("mistakes");
  const std::string file = t.file.string();
  const std::string head = "cells:\n  - name: zmp\n    cycle: ../runs/base/cycles/zmp\n";

  std::string e = scenario_error_of(t, head + "    trails: 30\n");
  EXPECT_THAT(e, HasSubstr(file));
  EXPECT_THAT(e, HasSubstr("line 4"));
  EXPECT_THAT(e, HasSubstr("cell 'zmp'"));
  EXPECT_THAT(e, HasSubstr("unknown field 'trails'"));

  e = scenario_error_of(t, head + "    trials: many\n");
  EXPECT_THAT(e, HasSubstr("cell 'zmp', field 'trials' must be a whole number"));
  EXPECT_THAT(e, HasSubstr("line 4"));
  e = scenario_error_of(t, head + "    trials: 2.5\n");
  EXPECT_THAT(e, HasSubstr("field 'trials' must be a whole number"));
  e = scenario_error_of(t, head + "    trials: 0\n");
  EXPECT_THAT(e, HasSubstr("field 'trials' must lie in [1, 100000]"));
  e = scenario_error_of(t, head + "    course_m: [1, 2]\n");
  EXPECT_THAT(e, HasSubstr("field 'course_m' must be a finite number, not a list"));
  e = scenario_error_of(t, head + "    course_m: -3\n");
  EXPECT_THAT(e, HasSubstr("field 'course_m' must be a length"));
  e = scenario_error_of(t, head + "    seed: -1\n");
  EXPECT_THAT(e, HasSubstr("field 'seed' must lie in"));
  e = scenario_error_of(t, head + "    policy: {a: 1}\n");
  EXPECT_THAT(e, HasSubstr("field 'policy' must be a string, not a mapping"));
  e = scenario_error_of(t, head + "    policy: best-ever\n");
  EXPECT_THAT(e, HasSubstr("unknown policy 'best-ever'"));
  e = scenario_error_of(t, head + "    trials: 3\n    trials: 4\n");
  EXPECT_THAT(e, HasSubstr("gives the field 'trials' twice"));
  e = scenario_error_of(t, head + "    uncertainty: stormy.json\n");
  EXPECT_THAT(e, HasSubstr("field 'uncertainty' is neither none, default nor a file"));
  e = scenario_error_of(t, head + "    gate_k: 0\n");
  EXPECT_THAT(e, HasSubstr("field 'gate_k' must be positive"));
  e = scenario_error_of(t, head + "    correction_rate_mm_per_s: -1\n");
  EXPECT_THAT(e, HasSubstr("field 'correction_rate_mm_per_s' must not be negative"));
  e = scenario_error_of(t, head + "    correction_interval: 2.5\n");
  EXPECT_THAT(e, HasSubstr("field 'correction_interval' must be a whole number"));
  e = scenario_error_of(t, head + "    physics: ode\n");
  EXPECT_THAT(e, HasSubstr("cell 'zmp', field 'physics' names an unknown physics engine 'ode'"));
  EXPECT_THAT(e, HasSubstr("line 4"));
  e = scenario_error_of(t, head + "    policy_dir: ../runs/base/policies/missing\n");
  EXPECT_THAT(e, HasSubstr("field 'policy_dir'"));
  EXPECT_THAT(e, HasSubstr("does not exist"));

  e = scenario_error_of(t, "cells:\n  - name: zmp\n    cycle: ../runs/base/cycles/gone\n");
  EXPECT_THAT(e, HasSubstr("cell 'zmp', field 'cycle'"));
  EXPECT_THAT(e, HasSubstr("runs/base/cycles/gone' does not exist"));
  e = scenario_error_of(t, "cells:\n  - name: zmp\n");
  EXPECT_THAT(e, HasSubstr("cell 'zmp' has no 'cycle'"));
  e = scenario_error_of(t, "cells:\n  - cycle: ../runs/base/cycles/zmp\n");
  EXPECT_THAT(e, HasSubstr("cell 1 of the list has no 'name'"));
  e = scenario_error_of(t, "cells:\n  - name: a/b\n    cycle: ../runs/base/cycles/zmp\n");
  EXPECT_THAT(e, HasSubstr("may hold only letters"));
  e = scenario_error_of(t, head + "  - name: zmp\n    cycle: ../runs/base/cycles/sine\n");
  EXPECT_THAT(e, HasSubstr("cell 2 repeats the name 'zmp' of cell 1"));
  EXPECT_THAT(e, HasSubstr("line 4"));
}

// A cell names its engine by the simulation's own names, Bullet when it names none.
TEST(Scenario, ACellNamesItsPhysicsEngineBySimulationsNames) {
  const Tree t = tree("physics");
  const std::string head = "cells:\n  - name: zmp\n    cycle: ../runs/base/cycles/zmp\n";
  EXPECT_EQ(load(t, head).cells.at(0).physics, sim::physics_name(sim::Physics::kBullet));
  for (const sim::Physics p : {sim::Physics::kBullet, sim::Physics::kMujoco}) {
    const std::string name = sim::physics_name(p);
    const Scenario s = load(t, head + "    physics: " + name + "\n");
    EXPECT_EQ(s.cells.at(0).physics, name);
    EXPECT_EQ(sim::parse_physics(s.cells.at(0).physics, "test"), p);
  }
}

TEST(Scenario, AFileThatIsNotAScenarioSaysSo) {
  const Tree t = tree("not-a-scenario");
  std::string e = scenario_error_of(t, "");
  EXPECT_THAT(e, HasSubstr("is empty; expected a 'cells:' list"));
  e = scenario_error_of(t, "cells: [\n  {name: zmp,\n");
  EXPECT_THAT(e, HasSubstr(t.file.string()));
  EXPECT_THAT(e, HasSubstr("not valid YAML or JSON"));
  EXPECT_THAT(e, HasSubstr("line "));
  e = scenario_error_of(t, "- name: zmp\n");
  EXPECT_THAT(e, HasSubstr("expected a mapping with a 'cells:' list, not a list"));
  e = scenario_error_of(t, "cells: []\n");
  EXPECT_THAT(e, HasSubstr("'cells' must be a non-empty list"));
  e = scenario_error_of(t, "cell:\n  - name: zmp\n");
  EXPECT_THAT(e, HasSubstr("unknown top-level field 'cell'"));
  e = scenario_error_of(
      t, "{\"cells\": [{\"name\": \"zmp\", \"cycle\": \"../runs/base/cycles/zmp\",}");
  EXPECT_THAT(e, HasSubstr("not valid YAML or JSON"));
  try {
    load_scenario(t.root / "matrix/absent.yaml");
    ADD_FAILURE();
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("cannot read scenario file"));
  }
}

TEST(Scenario, TheDefaultNightlyMatrixLoadsBesideThePipelinesOutputs) {
  // docs/nightly-scenarios.yaml points at ../runs/pipeline/...: lay out the same tree.
  const fs::path root = testing::temp_dir("scenario-nightly");
  fs::create_directories(root / "docs");
  const fs::path file = root / "docs/nightly-scenarios.yaml";
  fs::copy_file(testing::source_dir() / "docs/nightly-scenarios.yaml", file);
  for (const char* d : {"runs/pipeline/cycles/zmp", "runs/pipeline/cycles/sine",
                        "runs/pipeline/cycles/zmp-advised", "runs/pipeline/policies/zmp"}) {
    fs::create_directories(root / d);
  }
  const Scenario s = load_scenario(file);
  // Both engines open loop, advised, closed-loop as written and limited, sensor-joint every
  // timestep and every fifth, and the latter on the sine cycle (the transfer); then the ZMP cycle
  // open loop and Algorithm 1 again on MuJoCo.
  ASSERT_EQ(s.cells.size(), 10u);
  EXPECT_EQ(s.cells[6].name, "zmp-sensor-joint-interval-5");
  EXPECT_EQ(s.cells[6].options.correction_interval, 5);
  EXPECT_EQ(s.cells[7].name, "sine-sensor-joint-interval-5");
  EXPECT_EQ(s.cells[7].options.correction_interval, 5);
  EXPECT_FALSE(s.cells.front().options.correction_interval.has_value());
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    EXPECT_EQ(s.cells[i].physics, i < 8 ? "bullet" : "mujoco") << s.cells[i].name;
  }
  EXPECT_EQ(s.cells[8].cycle, s.cells[0].cycle);
  EXPECT_EQ(s.cells[9].policy, s.cells[3].policy);
  for (const auto& c : s.cells) {
    EXPECT_EQ(c.trials, 30) << c.name;
    EXPECT_DOUBLE_EQ(c.course_m, 11.3) << c.name;
    EXPECT_EQ(c.cycle.parent_path().filename(), "cycles") << c.name;
  }
}

}  // namespace
}  // namespace gaitcoach
