// `gaitcoach stand` as a user runs it: one JSON object on success, one clear line on bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "robot/joints.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

std::string nao_urdf() {
  return testing::read_file(testing::source_dir() / "robot/models/nao.urdf");
}

// Our own URDF with one piece of text replaced, written where a test can point --urdf at it.
fs::path nao_urdf_with(const std::string& test, const std::string& from, const std::string& to) {
  std::string text = nao_urdf();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "robot/models/nao.urdf no longer contains: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const fs::path path = testing::temp_dir(test) / "nao.urdf";
  std::ofstream(path) << text;
  return path;
}

const std::string kFootBox = "<geometry><box size=\"0.157 0.088 0.025\"/></geometry>";

// A failed run: a non-zero status that is not a signal, and exactly one line on stderr that
// starts with "error:" and contains every one of `words`.
TEST(CliStand, JsonIsOneObjectWithTheDocumentedFields) {
  // The model as written: no mass errors.
  const auto r = testing::run_gaitcoach("stand --seconds 1 --json --uncertainty none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << r.out;  // one value, nothing after it
  ASSERT_TRUE(j.is_object());
  for (const char* field : {"fallen", "seconds", "torso_height_m", "total_mass_kg", "fsr_total_kg",
                            "accelerometer", "steps_per_second"}) {
    EXPECT_TRUE(j.contains(field)) << field;
  }
  EXPECT_EQ(j["fallen"], false);
  EXPECT_NEAR(j["seconds"].get<double>(), 1.0, 0.021);
  ASSERT_TRUE(j["accelerometer"].is_array());
  ASSERT_EQ(j["accelerometer"].size(), 3u);
  for (const auto& a : j["accelerometer"]) EXPECT_TRUE(a.is_number());
  EXPECT_NEAR(j["accelerometer"][2].get<double>(), 9.81, 0.3);
  const double mass_kg = j["total_mass_kg"].get<double>();
  EXPECT_NEAR(mass_kg, 5.3054, 0.01);
  EXPECT_NEAR(j["fsr_total_kg"].get<double>(), mass_kg, 0.1 * mass_kg);
  EXPECT_GT(j["torso_height_m"].get<double>(), 0.25);
  EXPECT_GT(j["steps_per_second"].get<double>(), 0.0);
}

// Each foot stands on its whole sole: every FSR carries a share of its foot, and the FSRs'
// centre of pressure lies under the centre of mass, as statics demands.
void expect_soles_stand(const nlohmann::json& j) {
  ASSERT_TRUE(j["fsr_kg"].is_array());
  ASSERT_EQ(j["fsr_kg"].size(), 8u);
  for (int foot = 0; foot < 2; ++foot) {
    double load = 0.0;
    for (int k = 0; k < 4; ++k) load += j["fsr_kg"][4 * foot + k].get<double>();
    ASSERT_GT(load, 0.0);
    for (int k = 0; k < 4; ++k) {
      EXPECT_GE(j["fsr_kg"][4 * foot + k].get<double>() / load, 0.10) << "FSR " << 4 * foot + k;
    }
  }
  for (const char* part : {"both", "left", "right"}) {
    ASSERT_TRUE(j["cop_m"][part].is_array()) << part;
    ASSERT_EQ(j["cop_m"][part].size(), 2u) << part;
  }
  ASSERT_EQ(j["com_ground_m"].size(), 2u);
  const double dx = j["cop_m"]["both"][0].get<double>() - j["com_ground_m"][0].get<double>();
  const double dy = j["cop_m"]["both"][1].get<double>() - j["com_ground_m"][1].get<double>();
  EXPECT_LT(std::hypot(dx, dy), 0.005);
  // The left foot's pressure is on the left.
  EXPECT_GT(j["cop_m"]["left"][1].get<double>(), j["cop_m"]["right"][1].get<double>());
}

TEST(CliStand, EachFootStandsOnItsWholeSole) {
  const auto r = testing::run_gaitcoach("stand --seconds 10 --json --uncertainty none");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_soles_stand(nlohmann::json::parse(r.out));
}

// The joints' errors standing: one mean per joint, and the servos' calibration error of the
// default world shows in them (the servo holds its encoder's reading, offset from the angle).
TEST(CliStand, ReportsEachJointsErrorAndTheServoCalibrationShowsInIt) {
  std::map<std::string, double> rms;
  for (const std::string world : {"none", "default"}) {
    for (const std::string physics : {"bullet", "mujoco"}) {
      const auto r = testing::run_gaitcoach("stand --seconds 2 --json --uncertainty " + world +
                                            " --physics " + physics);
      ASSERT_EQ(r.status, 0) << r.err;
      const auto j = nlohmann::json::parse(r.out);
      ASSERT_TRUE(j["joint_error_mean_rad"].is_object());
      EXPECT_EQ(j["joint_error_mean_rad"].size(), joint_table().size());
      for (const auto& info : joint_table()) {
        EXPECT_TRUE(j["joint_error_mean_rad"][std::string(info.name)].is_number()) << info.name;
      }
      const std::string worst = j["joint_error_worst"]["joint"];
      EXPECT_EQ(j["joint_error_worst"]["mean_rad"], j["joint_error_mean_rad"][worst]);
      rms[world + "/" + physics] = j["joint_error_rms_rad"].get<double>();
    }
  }
  for (const std::string physics : {"bullet", "mujoco"}) {
    EXPECT_GT(rms["none/" + physics], 0.0) << physics;  // gravity sags a PD servo
    EXPECT_GT(rms["default/" + physics], rms["none/" + physics]) << physics;
  }
}

TEST(CliStand, BadSoleIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --sole stilts"),
                                 {"--sole", "stilts", "pads"});
}

// --physics mujoco: the same robot on the other engine stands on its whole soles too.
TEST(CliStand, EachFootStandsOnItsWholeSoleOnMujoco) {
  const auto r =
      testing::run_gaitcoach("stand --seconds 10 --json --uncertainty none --physics mujoco");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["physics"], "mujoco");
  expect_soles_stand(j);
}

TEST(CliStand, BadPhysicsIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --physics ode"),
                                 {"--physics", "ode", "mujoco"});
}

TEST(CliStand, BadServoDampingOrSolverIterationsIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --servo-damping soft"),
                                 {"--servo-damping", "soft", "implicit"});
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --solver-iterations 0"),
                                 {"--solver-iterations"});
}

// The servo law's damping is named in the output, so a reading can be traced to the law.
TEST(CliStand, NamesItsServoDamping) {
  const auto r = testing::run_gaitcoach(
      "stand --seconds 1 --json --physics-dt 0.002 --servo-damping implicit");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["servo_damping"], "implicit");
  EXPECT_EQ(j["fallen"], false);
}

TEST(CliStand, OfficialUrdfWithPrimitivesStands) {
  const fs::path official = testing::shared_dir() / "reference/nao_description_v50.urdf";
  if (!fs::exists(official)) GTEST_SKIP() << "no official URDF at " << official;
  const auto r = testing::run_gaitcoach("stand --seconds 1 --json --collision primitives --urdf '" +
                                        official.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fallen"], false);
  EXPECT_NEAR(j["total_mass_kg"].get<double>(), 5.3054, 0.01);
}

TEST(CliStand, OfficialUrdfWithPrimitivesGetsTheSameSoles) {
  const fs::path official = testing::shared_dir() / "reference/nao_description_v50.urdf";
  if (!fs::exists(official)) GTEST_SKIP() << "no official URDF at " << official;
  const auto r = testing::run_gaitcoach(
      "stand --seconds 10 --json --uncertainty none --collision primitives --urdf '" +
      official.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_soles_stand(nlohmann::json::parse(r.out));
}

TEST(CliStand, OfficialUrdfWithoutMeshesNamesThePackage) {
  const fs::path official = testing::shared_dir() / "reference/nao_description_v50.urdf";
  if (!fs::exists(official)) GTEST_SKIP() << "no official URDF at " << official;
  const auto r = testing::run_gaitcoach("stand --seconds 1 --urdf '" + official.string() + "'");
  testing::expect_one_line_error(r, {official.string(), "unknown package 'nao_meshes'"});
}

TEST(CliStand, HelpExplainsEveryFlag) {
  const auto r = testing::run_gaitcoach("stand --help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--seconds", "--urdf", "--package-path", "--collision", "--seed",
                           "--json", "--physics-dt", "--control-dt"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
}

TEST(CliStand, UnknownFlagIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --no-such-flag"),
                                 {"--no-such-flag"});
}

TEST(CliStand, BadSecondsIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds abc"),
                                 {"--seconds", "abc"});
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds -2"), {"--seconds"});
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds"), {"--seconds"});
}

TEST(CliStand, BadCollisionModeIsAOneLineError) {
  testing::expect_one_line_error(testing::run_gaitcoach("stand --seconds 1 --collision spheres"),
                                 {"--collision", "spheres"});
}

TEST(CliStand, MissingUrdfFileIsAOneLineError) {
  const fs::path path = testing::temp_dir("cli-missing-urdf") / "absent.urdf";
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"), {path.string()});
}

TEST(CliStand, MalformedUrdfIsAOneLineError) {
  const std::string text = nao_urdf();
  const fs::path path = testing::temp_dir("cli-malformed") / "truncated.urdf";
  std::ofstream(path) << text.substr(0, text.size() / 3);
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"),
      {path.string(), "not a valid URDF"});
}

TEST(CliStand, MissingMeshIsAOneLineError) {
  const fs::path path =
      nao_urdf_with("cli-missing-mesh", kFootBox,
                    "<geometry><mesh filename=\"meshes/no_such_foot.stl\"/></geometry>");
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"),
      {path.string(), "'l_ankle'", "no_such_foot.stl"});
}

TEST(CliStand, UnknownPackageIsAOneLineError) {
  const fs::path path =
      nao_urdf_with("cli-unknown-package", kFootBox,
                    "<geometry><mesh filename=\"package://no_such_pkg/foot.stl\"/></geometry>");
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"),
      {path.string(), "unknown package 'no_such_pkg'", "--package-path"});
}

TEST(CliStand, BadPackagePathSpecIsAOneLineError) {
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --package-path nameonly"),
      {"--package-path", "nameonly"});
}

TEST(CliStand, NegativeMassIsAOneLineError) {
  const fs::path path =
      nao_urdf_with("cli-negative-mass", "<mass value=\"0.38968\"/>", "<mass value=\"-0.38968\"/>");
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"),
      {path.string(), "'LThigh'", "mass"});
}

TEST(CliStand, JointWithoutLimitsIsAOneLineError) {
  const fs::path path = nao_urdf_with(
      "cli-no-limits",
      "<limit lower=\"-0.0923279\" upper=\"2.11255\" effort=\"3.023\" velocity=\"6.40239\"/>", "");
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --urdf '" + path.string() + "'"),
      {path.string(), "LKneePitch", "limit"});
}

TEST(CliStand, BadPhysicsStepIsAOneLineError) {
  testing::expect_one_line_error(
      testing::run_gaitcoach("stand --seconds 1 --physics-dt 0.003 --control-dt 0.02"),
      {"--control-dt"});
}

}  // namespace
}  // namespace gaitcoach
