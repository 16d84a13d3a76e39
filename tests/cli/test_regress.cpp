// `gaitcoach regress` as a nightly job runs it: the same build twice is "~", a damaged cycle is
// a regression with a failing exit status and a JUnit failure, a better cycle an improvement,
// and a broken scenario, baseline or history a one-line error before any simulation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/regress/regress.hpp"
#include "reports/history.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/joints.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"
#include "tests/support/xml_parse.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// 6 seeded trials on a 1 m course: a few seconds of simulation per run on two threads. With 6
// trials per side the smallest two-sided p either test can reach is 2/924 = 0.0022, so a
// verdict at alpha = 0.01 needs the two samples to separate completely (all damaged distances
// below all good ones, or every good trial finishing and every damaged one falling).
constexpr const char* kCell = "zmp";

// The issue's example damage, hip roll swing x 1.5, is not one whose effect the test can be sure
// of: what it does depends on the walk the cycle was captured from (on 6 trials it has finished
// more of the one-metre courses than the undamaged cycle, and fewer). Three times the swing tips
// the robot over within the first steps: a damage whose effect the test can be sure of.
constexpr double kDamage = 3.0;

class Regress : public ::testing::Test {
 protected:
  // ctest runs each test in a process of its own, two at a time: each process sets the suite up
  // in a folder of its own. A set-up that fails fails every test (SetUp), rather than leaving
  // them skipped, which ctest would count as passing.
  static void SetUpTestSuite() {
    root_ = new fs::path(testing::temp_dir("regress-" + std::to_string(::getpid())));
    setup_error_ = new std::string;
    const fs::path& r = *root_;
    // A real ZMP walk, captured: the cycle a nightly run plays.
    const auto walk =
        testing::run_gaitcoach("walk --engine zmp --trials 2 --distance 1 --threads 2 --out '" +
                               (r / "walk").string() + "'");
    if (walk.status != 0) {
      *setup_error_ = "gaitcoach walk failed: " + walk.err;
      return;
    }
    const auto capture = testing::run_gaitcoach("capture --trials '" + (r / "walk").string() +
                                                "' --out '" + (r / "cycle").string() + "'");
    if (capture.status != 0) {
      *setup_error_ = "gaitcoach capture failed: " + capture.err;
      return;
    }
    damage(r / "cycle", r / "damaged", kDamage);
    // Six trials carry a verdict only if every good trial finishes: the cells play in a world
    // of sensor noise alone, where the good cycle walks its metre on every seed (in the default
    // world the servo and floor errors fell one of six).
    std::ofstream(r / "sensors.json") << R"({"base": "none", "sensor_noise": {"enabled": true}})";
    for (const char* side : {"good", "damaged"}) {
      fs::create_directories(r / side);
      const std::string cycle = std::string(side) == "good" ? "../cycle" : "../damaged";
      // The same file name: both are the same scenario and cell in the history.
      std::ofstream(r / side / "nightly.yaml")
          << "cells:\n  - name: " << kCell << "\n    cycle: " << cycle
          << "\n    policy: open-loop\n    uncertainty: " << (r / "sensors.json").string()
          << "\n    trials: 6\n"
             "    course_m: 1.0\n    seed: 1\n";
    }
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*root_, ignored);
    delete root_;
    root_ = nullptr;
    delete setup_error_;
    setup_error_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(setup_error_->empty()) << *setup_error_; }

  // The hip roll swing scaled about its mean: the lateral sway grows by `factor`.
  static void damage(const fs::path& from, const fs::path& to, double factor) {
    fs::remove_all(to);
    fs::copy(from, to, fs::copy_options::recursive);
    CsvTable table = read_csv(to / "walk_cycle.csv");
    for (Joint j : {LHipRoll, RHipRoll}) {
      const std::size_t c = table.column(cycle_joint_column(j));
      double mean = 0.0;
      for (const auto& row : table.rows) mean += row[c];
      mean /= static_cast<double>(table.rows.size());
      for (auto& row : table.rows) row[c] = mean + factor * (row[c] - mean);
    }
    write_csv(to / "walk_cycle.csv", table);
  }

  static fs::path root() { return *root_; }
  static std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
  static testing::RunResult regress(const std::string& side, const std::string& args) {
    return testing::run_gaitcoach("regress --threads 2 --scenarios " +
                                  q(root() / side / "nightly.yaml") + " " + args);
  }
  static nlohmann::json json_of(const fs::path& p) {
    return nlohmann::json::parse(testing::read_file(p));
  }

  static fs::path* root_;
  static std::string* setup_error_;
};

fs::path* Regress::root_ = nullptr;
std::string* Regress::setup_error_ = nullptr;

testing::XmlElement junit(const fs::path& file) {
  return testing::parse_xml(testing::read_file(file));
}

TEST_F(Regress, SameBuildTwiceIsNoChangeAndDamageIsARegressionAndRepairAnImprovement) {
  const fs::path db = root() / "history.db";
  fs::remove(db);
  const std::string dbf = "--db " + q(db);

  // Night 1: nothing to compare with, reported as such, not a failure.
  const auto first = regress("good", dbf + " --junit " + q(root() / "junit1.xml"));
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_THAT(first.out, HasSubstr("no baseline"));
  EXPECT_THAT(first.out, HasSubstr("no earlier run of this cell"));
  {
    const auto x = junit(root() / "junit1.xml");
    EXPECT_EQ(x.attributes.at("skipped"), "1");
    EXPECT_EQ(x.attributes.at("failures"), "0");
  }

  // Night 2, same build and seeds: bit-identical trials, every cell "~", exit 0.
  const auto second = regress("good", dbf + " --update-baseline --out " + q(root() / "out2") +
                                          " --junit " + q(root() / "junit2.xml"));
  ASSERT_EQ(second.status, 0) << second.err << second.out;
  const auto j2 = json_of(root() / "out2/regress.json");
  ASSERT_EQ(j2["cells"].size(), 1u);
  const auto& c2 = j2["cells"][0];
  EXPECT_EQ(c2["verdict"], "~");
  EXPECT_EQ(c2["distance"]["p_two_sided"], 1.0);
  EXPECT_EQ(c2["distance"]["median_change_cm"], 0.0);
  // Fisher's p for two equal tables is 1 up to the rounding of its sum, as in test_stats.cpp
  // (4 of 6 finished against 4 of 6, for one, gives 1 - 1.1e-16).
  EXPECT_NEAR(c2["finishes"]["p_two_sided"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(c2["evaluation"]["trials"].size(), 6u);
  // Trial by trial the same seeds walked the same: every pair tied.
  EXPECT_EQ(c2["paired"]["pairs"], 6);
  EXPECT_EQ(c2["paired"]["tied"], 6);
  EXPECT_EQ(c2["paired"]["sign_test_p_two_sided"], 1.0);
  EXPECT_THAT(second.out, HasSubstr("0 / 0 / 6"));
  EXPECT_EQ(j2["baseline_updated"], true);
  // "~", never a percentage, for a change within noise.
  EXPECT_THAT(second.out, HasSubstr(" ~ "));
  EXPECT_THAT(second.out, Not(HasSubstr("%")));
  EXPECT_TRUE(fs::exists(root() / "out2/regress.md"));
  EXPECT_TRUE(fs::exists(root() / "out2/trend_zmp.png"));
  EXPECT_TRUE(fs::exists(root() / "out2/trend_zmp.csv"));
  EXPECT_THAT(testing::read_file(root() / "out2/regress.md"), HasSubstr("(trend_zmp.png)"));
  {
    const auto x = junit(root() / "junit2.xml");
    EXPECT_EQ(x.attributes.at("tests"), "1");
    EXPECT_EQ(x.attributes.at("failures"), "0");
    EXPECT_EQ(x.attributes.at("errors"), "0");
    EXPECT_EQ(x.attributes.at("skipped"), "0");
    const auto* tc = x.child("testcase");
    ASSERT_NE(tc, nullptr);
    EXPECT_EQ(tc->attributes.at("classname"), "nightly.yaml");
    EXPECT_EQ(tc->attributes.at("name"), kCell);
    EXPECT_GT(std::stod(tc->attributes.at("time")), 0.0);
    EXPECT_EQ(tc->child("failure"), nullptr);
  }

  // Night 3: the hip roll swing 1.5 times larger. Worse, significantly: exit 3, a failure.
  const auto third = regress(
      "damaged", dbf + " --out " + q(root() / "out3") + " --junit " + q(root() / "junit3.xml"));
  EXPECT_EQ(third.status, kExitRegressed) << third.err << third.out;
  const auto j3 = json_of(root() / "out3/regress.json");
  const auto& c3 = j3["cells"][0];
  EXPECT_EQ(c3["verdict"], "regressed") << c3.dump(2);
  EXPECT_LT(c3["current"]["median_cm"].get<double>(), c3["baseline"]["median_cm"].get<double>());
  EXPECT_EQ(j3["exit_status"], kExitRegressed);
  // Beside the verdict, the pairs: their counts and the sign test over them.
  const auto& p3 = c3["paired"];
  ASSERT_TRUE(p3.is_object()) << c3.dump(2);
  const int shorter = p3["shorter"].get<int>();
  const int further = p3["further"].get<int>();
  EXPECT_EQ(shorter + further + p3["tied"].get<int>(), 6);
  EXPECT_GT(shorter, further);
  EXPECT_DOUBLE_EQ(p3["sign_test_p_two_sided"].get<double>(),
                   sign_test(further, shorter + further).p_two_sided);
  {
    const auto x = junit(root() / "junit3.xml");
    EXPECT_EQ(x.attributes.at("failures"), "1");
    const auto* failure = x.child("testcase")->child("failure");
    ASSERT_NE(failure, nullptr);
    EXPECT_EQ(failure->attributes.at("type"), "regression");
    const std::string message = failure->attributes.at("message");
    EXPECT_THAT(message, HasSubstr("zmp regressed"));
    EXPECT_THAT(message, HasSubstr("Mann-Whitney U p = "));
    EXPECT_THAT(message, HasSubstr("Fisher p = "));
    EXPECT_THAT(message, HasSubstr("on the same seeds shorter in " + std::to_string(shorter)));
  }
  EXPECT_THAT(third.out, HasSubstr("regressed"));

  // The trend now has three runs, the marked baseline (night 2) among them.
  const std::string trend_text = testing::read_file(root() / "out3/trend_zmp.csv");
  EXPECT_EQ(std::count(trend_text.begin(), trend_text.end(), '\n'), 4) << trend_text;
  EXPECT_THAT(trend_text, HasSubstr("marked baseline; compared with"));

  // Night 4: the good cycle against night 3's file: an improvement, exit 0.
  const auto fourth = regress("good", dbf + " --baseline " + q(root() / "out3/regress.json") +
                                          " --out " + q(root() / "out4"));
  EXPECT_EQ(fourth.status, 0) << fourth.err << fourth.out;
  EXPECT_EQ(json_of(root() / "out4/regress.json")["cells"][0]["verdict"], "improved");
  EXPECT_THAT(fourth.out, HasSubstr("improved"));

  // The marked baseline and a regress run id resolve without running anything (--power).
  const auto marked = regress("good", dbf + " --baseline marked --power --power-repetitions 50");
  EXPECT_EQ(marked.status, 0) << marked.err;
  EXPECT_THAT(marked.out, HasSubstr("history run " + std::to_string(c2["run_id"].get<int>())));
  const auto by_id = regress("good", dbf + " --power --power-repetitions 50 --baseline " +
                                         std::to_string(j3["regress_run"].get<int>()));
  EXPECT_EQ(by_id.status, 0) << by_id.err;
  EXPECT_THAT(by_id.out, HasSubstr("history run " + std::to_string(c3["run_id"].get<int>())));
}

// A cell may name its engine: the nightly matrix then regresses one policy on both, and each
// cell's trials are those `evaluate --physics` gives for the same cycle and seeds. The damaged
// cycle falls within the course, where the two engines part.
TEST_F(Regress, EachCellRunsOnTheEngineItNames) {
  const fs::path dir = root() / "engines";
  fs::create_directories(dir);
  std::ofstream(dir / "nightly.yaml")
      << "cells:\n"
         "  - {name: on-bullet, cycle: ../damaged, trials: 2, course_m: 1.0, seed: 3}\n"
         "  - {name: on-mujoco, cycle: ../damaged, trials: 2, course_m: 1.0, seed: 3, "
         "physics: mujoco}\n";
  const auto r = regress("engines", "--db " + q(dir / "history.db") + " --out " + q(dir / "out"));
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto j = json_of(dir / "out/regress.json");
  ASSERT_EQ(j["cells"].size(), 2u);
  for (const auto& [index, physics] : {std::pair<int, const char*>{0, "bullet"}, {1, "mujoco"}}) {
    const auto& cell = j["cells"][static_cast<std::size_t>(index)];
    EXPECT_EQ(cell["config"]["physics"], physics);
    const fs::path out = dir / (std::string("evaluate-") + physics);
    const auto e =
        testing::run_gaitcoach("evaluate --cycle " + q(root() / "damaged") +
                               " --trials 2 --course 1.0 --seed 3 " + "--threads 2 --physics " +
                               physics + " --db " + q(dir / "evaluate.db") + " --out " + q(out));
    ASSERT_EQ(e.status, 0) << e.err;
    EXPECT_EQ(cell["current"]["median_cm"].get<double>(),
              json_of(out / "evaluation.json")["median_cm"].get<double>())
        << physics;
  }
  EXPECT_NE(j["cells"][0]["current"]["median_cm"], j["cells"][1]["current"]["median_cm"]);
}

// Every evaluation names the engine that ran it: `film` re-simulates a trial on that engine (a
// MuJoCo trial filmed on Bullet would walk another distance), `compare` names a pairing's
// engines, and the results history keeps the two engines' runs apart.
TEST_F(Regress, AnEvaluationNamesItsEngineAndIsFilmedAndComparedOnIt) {
  const fs::path dir = root() / "named-engines";
  fs::create_directories(dir);
  for (const char* physics : {"bullet", "mujoco"}) {
    const fs::path out = dir / physics;
    const auto e = testing::run_gaitcoach(
        "evaluate --cycle " + q(root() / "damaged") + " --trials 2 --course 1.0 --seed 3 " +
        "--threads 2 --physics " + physics + " --db " + q(dir / "history.db") + " --out " + q(out));
    ASSERT_EQ(e.status, 0) << e.err;
    const auto j = json_of(out / "evaluation.json");
    EXPECT_EQ(j["physics"], physics);
    // Filmed with the default flags, which are Bullet's: the recorded engine is the one used.
    const auto f =
        testing::run_gaitcoach("film --trial " + q(out) + " --index 1 --every 50 --out " +
                               q(dir / (std::string(physics) + ".png")));
    ASSERT_EQ(f.status, 0) << f.err;
    EXPECT_THAT(f.err, Not(HasSubstr("differs from the recorded one"))) << physics;
    char recorded[64];
    std::snprintf(recorded, sizeof recorded, "%.1f cm in",
                  j["trials"][1]["distance_cm"].get<double>());
    EXPECT_THAT(f.out, HasSubstr(recorded)) << physics;
  }
  const auto c = testing::run_gaitcoach("compare --baseline " + q(dir / "bullet") +
                                        " --candidate " + q(dir / "mujoco"));
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_THAT(c.out, HasSubstr("open-loop (1 evaluation, 2 trials)"));
  EXPECT_THAT(c.out, HasSubstr("open-loop on mujoco (1 evaluation, 2 trials)"));
  EXPECT_THAT(c.out, Not(HasSubstr("on bullet")));
  const auto runs = History::open(dir / "history.db").runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NE(runs[0].info.config_hash, runs[1].info.config_hash);
}

// The servo damping and the solver's iterations are recorded like the steps: a film re-simulates
// the trial with them, and the history keeps such a run apart from the defaults' run. The cycle
// knows the settings it was recorded with, and playing it with others is said.
TEST_F(Regress, AnEvaluationOfOtherSimulatorSettingsIsFilmedWithThem) {
  const fs::path dir = root() / "settings";
  fs::create_directories(dir);
  const auto cycle = json_of(root() / "damaged" / "cycle.json");
  ASSERT_TRUE(cycle.contains("recorded_with")) << cycle.dump();
  EXPECT_EQ(cycle["recorded_with"]["physics_dt_s"], 0.001);
  EXPECT_EQ(cycle["recorded_with"]["servo_damping"], "explicit");
  const std::string common = "evaluate --cycle " + q(root() / "damaged") +
                             " --trials 2 --course 1.0 --seed 3 --threads 2 --db " +
                             q(dir / "history.db");
  const auto d = testing::run_gaitcoach(common + " --out " + q(dir / "default"));
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_THAT(d.err, Not(HasSubstr("other simulator settings")));
  const fs::path out = dir / "implicit";
  const auto e = testing::run_gaitcoach(
      common + " --physics-dt 0.002 --servo-damping implicit --solver-iterations 5 --out " +
      q(out));
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_THAT(e.err, HasSubstr("recorded with other simulator settings: physics_dt_s 0.001 (now "
                               "0.002), servo_damping \"explicit\" (now \"implicit\"), "
                               "solver_iterations 10 (now 5)"));
  const auto j = json_of(out / "evaluation.json");
  EXPECT_EQ(j["servo_damping"], "implicit");
  EXPECT_EQ(j["solver_iterations"], 5);
  const auto f = testing::run_gaitcoach("film --trial " + q(out) + " --index 1 --every 50 --out " +
                                        q(dir / "implicit.png"));
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_THAT(f.err, Not(HasSubstr("differs from the recorded one")));
  char recorded[64];
  std::snprintf(recorded, sizeof recorded, "%.1f cm in",
                j["trials"][1]["distance_cm"].get<double>());
  EXPECT_THAT(f.out, HasSubstr(recorded));
  const auto runs = History::open(dir / "history.db").runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NE(runs[0].info.config_hash, runs[1].info.config_hash);
}

TEST_F(Regress, BrokenInputFailsWithOneLineBeforeAnySimulation) {
  const fs::path dir = root() / "broken";
  fs::create_directories(dir);
  const std::string db = "--db " + q(dir / "history.db");

  std::ofstream(dir / "garbage.json") << "{ this is not json";
  testing::expect_one_line_error(regress("good", db + " --baseline " + q(dir / "garbage.json")),
                                 {"garbage.json", "not valid JSON"});
  std::ofstream(dir / "other.json") << R"({"policy": "open-loop"})";
  testing::expect_one_line_error(regress("good", db + " --baseline " + q(dir / "other.json")),
                                 {"other.json", "is not a regress.json"});
  std::ofstream(dir / "truncated.json")
      << R"({"format": "gaitcoach-regress", "version": 1, "cells": [{"name": "zmp",
             "evaluation": {"policy": "open-loop", "course_cm": 100, "trials": [
               {"seed": 1, "fell": true, "time_s": 3, "fall_direction": "left"}]}}]})";
  testing::expect_one_line_error(regress("good", db + " --baseline " + q(dir / "truncated.json")),
                                 {"truncated.json", "cell 1 ('zmp')", "distance_cm"});
  testing::expect_one_line_error(regress("good", db + " --baseline 424242"),
                                 {"--baseline 424242", "has no run with that id"});
  testing::expect_one_line_error(regress("good", db + " --baseline no-such-file.json"),
                                 {"no-such-file.json", "neither latest, marked"});

  std::ofstream(dir / "not-a-db.db") << "just text, long enough to be read as a header ......";
  testing::expect_one_line_error(regress("good", "--db " + q(dir / "not-a-db.db")),
                                 {"not-a-db.db", "is not a SQLite database"});

  std::ofstream(dir / "broken.yaml")
      << "cells:\n  - name: zmp\n    cycle: ../cycle\n    trials: [\n";
  const auto r = testing::run_gaitcoach("regress " + db + " --scenarios " + q(dir / "broken.yaml"));
  testing::expect_one_line_error(r, {"broken.yaml", "not valid YAML or JSON", "line "});
  std::ofstream(dir / "typo.yaml") << "cells:\n  - name: zmp\n    cycle: ../cycle\n    seeds: 3\n";
  testing::expect_one_line_error(
      testing::run_gaitcoach("regress " + db + " --scenarios " + q(dir / "typo.yaml")),
      {"typo.yaml", "line 4", "cell 'zmp'", "unknown field 'seeds'"});
  // A policy option the cell's policy does not have.
  std::ofstream(dir / "misfit.yaml")
      << "cells:\n  - name: zmp\n    cycle: ../cycle\n    gate_k: 2\n";
  testing::expect_one_line_error(
      testing::run_gaitcoach("regress " + db + " --scenarios " + q(dir / "misfit.yaml")),
      {"misfit.yaml", "cell 'zmp'", "gate-k", "open-loop"});
}

TEST(RegressLabel, GroupsARegressRunsCellsInTheConfigHash) {
  const std::string stored = regress_config_hash("0123456789abcdef", "2024-05-01T02:00:00Z/42");
  EXPECT_EQ(regress_label(stored), "2024-05-01T02:00:00Z/42");
  EXPECT_EQ(cell_config_hash(stored), "0123456789abcdef");
  EXPECT_FALSE(regress_label("0123456789abcdef").has_value());
  EXPECT_EQ(cell_config_hash("pipeline"), "pipeline");
}

}  // namespace
}  // namespace gaitcoach
