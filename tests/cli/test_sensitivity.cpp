// `gaitcoach sensitivity`: the playback's distance with one uncertainty source scaled at a time,
// the same at any thread count, each cell what `evaluate` gives in that world.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reports/history.hpp"
#include "robot/io/csv_table.hpp"
#include "sim/uncertainty.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

class CliSensitivity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A folder of this process's own: ctest runs this suite's tests as parallel processes.
    dir_ = new fs::path(testing::temp_dir("cli-sensitivity-" + std::to_string(::getpid())));
    CycleDirectory c;
    c.cycle = testing::stepping_cycle();
    c.sensors = testing::still_sensor_model(c.cycle.T());
    c.info = {{"engine", "stepping (test)"}};
    save_cycle_directory(*dir_ / "cycle", c);
  }
  static void TearDownTestSuite() { delete dir_; }

  // A short sweep: a stepping cycle that walks nowhere, stopped after 2 simulated seconds.
  static testing::RunResult sweep(const std::string& name, const std::string& flags) {
    return testing::run_gaitcoach("sensitivity --cycle '" + (*dir_ / "cycle").string() +
                                  "' --trials 2 --course 0.5 --max-seconds 2 --db '" +
                                  (*dir_ / (name + ".db")).string() + "' --out '" +
                                  (*dir_ / name).string() + "' " + flags);
  }
  static fs::path* dir_;
};
fs::path* CliSensitivity::dir_ = nullptr;

TEST_F(CliSensitivity, SameFilesAtOneAndTwoThreads) {
  const std::string flags =
      "--sources mass,pushes --scales 0,2 --engine zmp --engine-distance 0.2 --threads ";
  const auto one = sweep("one", flags + "1");
  ASSERT_EQ(one.status, 0) << one.err;
  const auto two = sweep("two", flags + "2");
  ASSERT_EQ(two.status, 0) << two.err;
  for (const char* file : {"sensitivity.csv", "sensitivity.json"}) {
    const std::string a = testing::read_file(*dir_ / "one" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, testing::read_file(*dir_ / "two" / file)) << file;
  }
  EXPECT_GT(fs::file_size(*dir_ / "one" / "sensitivity.png"), 1000u);

  // One row per source and scale, in the order given, with the engine's completions.
  const std::string csv = testing::read_file(*dir_ / "one" / "sensitivity.csv");
  std::vector<std::string> lines;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << csv;
  EXPECT_EQ(lines[0], "source,scale,trials,median_cm,q25_cm,q75_cm,finished,engine_completed");
  EXPECT_THAT(lines[1], StartsWith("mass,0,2,"));
  EXPECT_THAT(lines[2], StartsWith("mass,2,2,"));
  EXPECT_THAT(lines[3], StartsWith("pushes,0,2,"));
  EXPECT_THAT(lines[4], StartsWith("pushes,2,2,"));
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_NE(lines[i].back(), ',') << lines[i];

  const auto j = nlohmann::json::parse(testing::read_file(*dir_ / "one" / "sensitivity.json"));
  EXPECT_EQ(j["base"], "default");
  EXPECT_EQ(j["engine"], "zmp");
  EXPECT_EQ(j["course_m"], 0.5);
  EXPECT_EQ(j["seeds"], nlohmann::json::array({1, 2}));
  EXPECT_FALSE(j.contains("threads"));
  ASSERT_EQ(j["cells"].size(), 4u);
  for (const auto& cell : j["cells"]) {
    const std::string source = cell["source"];
    EXPECT_EQ(cell["uncertainty"][source]["enabled"], true) << source;
    EXPECT_EQ(cell["uncertainty"][source]["scale"], cell["scale"]) << source;
    // The others as the default world has them.
    const auto defaults = nlohmann::json::parse(uncertainty_json(UncertaintyConfig::defaults()));
    for (const std::string other :
         {"servo", "sensor_noise", "friction_patches", "floor", "mass", "pushes"}) {
      if (other == source) continue;
      EXPECT_EQ(cell["uncertainty"][other], defaults[other]) << source << " cell, " << other;
    }
    EXPECT_EQ(cell["playback_trials"].size(), 2u);
    EXPECT_EQ(cell["engine_trials"].size(), 2u);
    EXPECT_TRUE(cell["engine_completed"].is_number());
  }

  EXPECT_THAT(one.out, HasSubstr("pushes"));
  EXPECT_THAT(one.out, HasSubstr("median cm"));
  // Each cell is an evaluation in the results history.
  const History history = History::open(*dir_ / "one.db");
  const auto runs = history.runs();
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[1].info.scenario, "sensitivity");
  EXPECT_EQ(runs[1].info.cell, "sensitivity:default+mass@2/open-loop@cycle");
  EXPECT_EQ(runs[1].uncertainty, "default+mass@2");
  EXPECT_EQ(runs[1].trials, 2);
  EXPECT_EQ(runs[1].policy, "open-loop");
  EXPECT_NE(runs[0].info.config_hash, runs[1].info.config_hash);
}

TEST_F(CliSensitivity, ACellIsTheEvaluationOfItsWorld) {
  const auto r = sweep("cell", "--base none --sources mass --scales 1 --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ofstream(*dir_ / "mass.json") << R"({"base": "none", "mass": {"enabled": true}})";
  const auto e = testing::run_gaitcoach(
      "evaluate --policy open-loop --cycle '" + (*dir_ / "cycle").string() +
      "' --trials 2 --course 0.5 --max-seconds 2 --threads 2 --uncertainty '" +
      (*dir_ / "mass.json").string() + "' --db '" + (*dir_ / "cell.db").string() + "' --out '" +
      (*dir_ / "evaluation").string() + "'");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto s = nlohmann::json::parse(testing::read_file(*dir_ / "cell" / "sensitivity.json"));
  const auto v =
      nlohmann::json::parse(testing::read_file(*dir_ / "evaluation" / "evaluation.json"));
  const auto& trials = s["cells"][0]["playback_trials"];
  ASSERT_EQ(trials.size(), v["trials"].size());
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i]["seed"], v["trials"][i]["seed"]);
    EXPECT_EQ(trials[i]["distance_cm"], v["trials"][i]["distance_cm"]) << i;
    EXPECT_EQ(trials[i]["time_s"], v["trials"][i]["time_s"]) << i;
  }
  EXPECT_EQ(s["cells"][0]["median_cm"], v["median_cm"]);
  EXPECT_TRUE(s["cells"][0]["engine_completed"].is_null());
  // Without --engine the column is there and empty.
  EXPECT_THAT(testing::read_file(*dir_ / "cell" / "sensitivity.csv"), HasSubstr("\nmass,1,2,"));
  EXPECT_EQ(testing::read_file(*dir_ / "cell" / "sensitivity.csv").back(), '\n');
}

TEST_F(CliSensitivity, BadSourcesOrScalesIsOneLineExitTwoAndNothingWritten) {
  struct Bad {
    std::string flags, flag, value;
  };
  const std::vector<Bad> bad = {
      {"--sources wind", "--sources", "'wind'"},
      {"--sources 'servo,,mass'", "--sources", "servo,,mass"},
      {"--sources servo,servo", "--sources", "'servo'"},
      {"--sources ''", "--sources", "no source"},
      {"--scales abc", "--scales", "'abc'"},
      {"--scales 1,-1", "--scales", "'-1'"},
      {"--scales nan", "--scales", "'nan'"},
      {"--scales ''", "--scales", "no scale"},
      {"--scales 0.5,11", "--scales", "'11'"},
      {"--scales '1,,2'", "--scales", "1,,2"},
      {"--scales 1,1", "--scales", "'1'"},
      // In range, but the patches' friction would reach zero: the validator's refusal.
      {"--sources friction_patches --scales 10", "--scales 10 for friction_patches", "reaches 1"},
  };
  for (const auto& b : bad) {
    const auto r = sweep("bad", b.flags);
    EXPECT_EQ(r.status, 2) << b.flags << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("error: " + b.flag)) << b.flags;
    EXPECT_THAT(r.err, HasSubstr(b.value)) << b.flags;
    if (b.flag == "--sources") {
      EXPECT_THAT(r.err, HasSubstr("servo, sensor_noise")) << r.err;
    }
    if (b.flag == "--scales") {
      EXPECT_THAT(r.err, HasSubstr("from 0 to 10")) << r.err;
    }
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(*dir_ / "bad")) << b.flags;
    EXPECT_FALSE(fs::exists(*dir_ / "bad.db")) << b.flags;
  }
  // Flags that would make the sweep's rows meaningless.
  const auto noise = sweep("bad", "--no-noise");
  EXPECT_EQ(noise.status, 2);
  EXPECT_THAT(noise.err, HasSubstr("--sources sensor_noise"));
  const auto base = sweep("bad", "--base none --uncertainty default");
  EXPECT_EQ(base.status, 2);
  EXPECT_THAT(base.err, HasSubstr("--base none"));
  // Engine flags without an engine would do nothing.
  const auto speed = sweep("bad", "--speed 0.2");
  EXPECT_EQ(speed.status, 2);
  EXPECT_THAT(speed.err, HasSubstr("--speed"));
  EXPECT_FALSE(fs::exists(*dir_ / "bad"));
}

TEST(CliSensitivityHelp, DescribesEveryFlag) {
  const auto r = testing::run_gaitcoach("sensitivity --help");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* flag :
       {"--cycle", "--engine ", "--engine-distance", "--speed", "--param", "--sources", "--scales",
        "--base", "--trials", "--seed", "--threads", "--course", "--max-seconds", "--out", "--db",
        "--scenario", "--uncertainty", "--urdf", "--physics-dt"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
  EXPECT_THAT(r.out, HasSubstr("servo,sensor_noise,friction_patches,floor,mass,pushes"));
  EXPECT_THAT(testing::run_gaitcoach("--help").out, HasSubstr("sensitivity"));
  EXPECT_THAT(testing::run_gaitcoach("--help").out, HasSubstr("uncertainty"));
}

}  // namespace
}  // namespace gaitcoach
