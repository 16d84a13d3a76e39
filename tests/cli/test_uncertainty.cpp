// `gaitcoach uncertainty show`: the effective parameters of an uncertainty spec, as a JSON file
// that --uncertainty reads back to the same world.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "controller/cli/uncertainty_spec.hpp"
#include "robot/error.hpp"
#include "sim/uncertainty.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

fs::path write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

TEST(CliUncertainty, ShowPrintsEveryParameterTheSensorSigmasAndTheCarpet) {
  const auto r = testing::run_gaitcoach("uncertainty show");
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << r.out;
  const SimConfig simulation;
  EXPECT_EQ(j["scale"], 1.0);
  for (const auto& source : cli::uncertainty_source_names()) {
    ASSERT_TRUE(j.contains(source)) << source;
    EXPECT_TRUE(j[source].contains("enabled")) << source;
    EXPECT_TRUE(j[source].contains("scale")) << source;
  }
  const UncertaintyConfig d = UncertaintyConfig::defaults();
  EXPECT_EQ(j["servo"]["enabled"], d.servo.enabled);
  EXPECT_EQ(j["pushes"]["force_n"], d.pushes.force_n);
  EXPECT_EQ(j["sensor_noise_sigmas"]["accelerometer_sigma_mps2"],
            simulation.noise.accelerometer_sigma_mps2);
  EXPECT_EQ(j["sensor_noise_sigmas"]["fsr_sigma_kg"], simulation.noise.fsr_sigma_kg);
  EXPECT_EQ(j["sensor_noise_sigmas"]["encoder_bits"], simulation.noise.encoder_bits);
  EXPECT_EQ(j["carpet"]["friction"], simulation.floor.friction);
  EXPECT_EQ(j["carpet"]["stiffness_npm_per_m2"], simulation.floor.stiffness_npm_per_m2);
}

TEST(CliUncertainty, ShownFileReadsBackToTheSameConfig) {
  const fs::path dir = testing::temp_dir("cli-uncertainty-roundtrip");
  const fs::path custom = write(dir / "custom.json", R"({"scale": 0.5, "pushes": {"enabled": false},
      "servo": {"enabled": true, "backlash_rad": 0.004}, "floor": {"scale": 2.5}})");
  for (const std::string& spec : std::vector<std::string>{"default", "none", custom.string()}) {
    const auto shown = testing::run_gaitcoach("uncertainty show --uncertainty '" + spec + "'");
    ASSERT_EQ(shown.status, 0) << spec << ": " << shown.err;
    const fs::path file = write(dir / "shown.json", shown.out);
    const auto again =
        testing::run_gaitcoach("uncertainty show --uncertainty '" + file.string() + "'");
    ASSERT_EQ(again.status, 0) << spec << ": " << again.err;
    EXPECT_EQ(again.out, shown.out) << spec;
    // In process too: the loader every --uncertainty goes through gives the same parameters.
    EXPECT_EQ(uncertainty_json(load_uncertainty(file.string())),
              uncertainty_json(load_uncertainty(spec)))
        << spec;
  }
  // The custom file's values are the ones shown.
  const auto j = nlohmann::json::parse(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + custom.string() + "'").out);
  EXPECT_EQ(j["scale"], 0.5);
  EXPECT_EQ(j["pushes"]["enabled"], false);
  EXPECT_EQ(j["servo"]["enabled"], true);
  EXPECT_EQ(j["servo"]["backlash_rad"], 0.004);
  EXPECT_EQ(j["floor"]["scale"], 2.5);
}

TEST(CliUncertainty, AnEditedFixedSectionIsRefusedNotIgnored) {
  const fs::path dir = testing::temp_dir("cli-uncertainty-fixed");
  nlohmann::json j = nlohmann::json::parse(testing::run_gaitcoach("uncertainty show").out);
  j["carpet"]["friction"] = 0.9;
  const fs::path carpet = write(dir / "carpet.json", j.dump(2));
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + carpet.string() + "'"),
      {carpet.string(), "carpet.friction", "0.9", "0.8"});
  j = nlohmann::json::parse(testing::run_gaitcoach("uncertainty show").out);
  j["sensor_noise_sigmas"]["gyro"] = 1.0;
  const fs::path unknown = write(dir / "unknown.json", j.dump(2));
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + unknown.string() + "'"),
      {unknown.string(), "sensor_noise_sigmas.gyro"});
  // An error of the uncertainty parameters themselves names the user's file, not a copy.
  j = nlohmann::json::parse(testing::run_gaitcoach("uncertainty show").out);
  j["mass"]["scale"] = 11;
  const fs::path range = write(dir / "range.json", j.dump(2));
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + range.string() + "'"),
      {range.string() + ": 'mass.scale'"});
}

TEST(CliUncertainty, BadSpecOrSubCommandIsOneLineExitTwo) {
  const fs::path dir = testing::temp_dir("cli-uncertainty-bad");
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty nowhere.json"), {"nowhere.json"});
  const fs::path broken = write(dir / "broken.json", "{\"scale\": ");
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + broken.string() + "'"),
      {broken.string(), "not valid JSON"});
  const fs::path key = write(dir / "key.json", R"({"wind": {"enabled": true}})");
  testing::expect_one_line_error(
      testing::run_gaitcoach("uncertainty show --uncertainty '" + key.string() + "'"),
      {key.string(), "wind"});
  testing::expect_one_line_error(testing::run_gaitcoach("uncertainty"), {"show"});
  testing::expect_one_line_error(testing::run_gaitcoach("uncertainty list"), {"'list'", "show"});
}

TEST(UncertaintySources, AreTheSectionsOfTheUncertaintyJsonThatSwitch) {
  const auto j = nlohmann::json::parse(uncertainty_json(UncertaintyConfig::defaults()));
  std::vector<std::string> switched;
  for (const auto& [key, value] : j.items()) {
    if (value.is_object() && value.contains("enabled")) switched.push_back(key);
  }
  std::vector<std::string> names = cli::uncertainty_source_names();
  std::sort(names.begin(), names.end());
  std::sort(switched.begin(), switched.end());
  EXPECT_EQ(names, switched);
}

TEST(UncertaintySources, ScalingOneSourceLeavesTheOthersAsTheBaseHadThem) {
  const UncertaintyConfig base = UncertaintyConfig::none();
  for (const auto& source : cli::uncertainty_source_names()) {
    const UncertaintyConfig c = cli::with_source_scaled(base, source, 2.0);
    auto j = nlohmann::json::parse(uncertainty_json(c));
    EXPECT_EQ(j[source]["enabled"], true) << source;
    EXPECT_EQ(j[source]["scale"], 2.0) << source;
    auto b = nlohmann::json::parse(uncertainty_json(base));
    j.erase(source);
    b.erase(source);
    EXPECT_EQ(j, b) << source;
  }
  EXPECT_THROW(cli::with_source_scaled(base, "wind", 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace gaitcoach
