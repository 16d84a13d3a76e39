// The Nao model: gaitcoach's own robot/models/nao.urdf against the published numbers and the
// official ROS nao_description model, and the loader's answers to bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "robot/error.hpp"
#include "robot/joints.hpp"
#include "robot/model.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Published V50 figures (nao-facts.md): total mass and the leg's link offsets.
constexpr double kPublishedMassKg = 5.3054;
constexpr double kHipOffsetY_m = 0.050;
constexpr double kHipOffsetZ_m = 0.085;
constexpr double kThighLength_m = 0.100;
constexpr double kTibiaLength_m = 0.1029;
constexpr double kFootHeight_m = 0.04511;  // the V50 URDF's value, which our model uses

fs::path official_urdf() {
  return testing::shared_dir() / "reference/nao_description_v50.urdf";
}

RobotModel load_official(CollisionMode mode) {
  LoadOptions options;
  options.collision = mode;
  return load_urdf_file(official_urdf(), options);
}

#define SKIP_WITHOUT_OFFICIAL_URDF()                                           \
  if (!fs::exists(official_urdf())) {                                          \
    GTEST_SKIP() << "no official URDF at " << official_urdf() << "; skipping"; \
  }

const std::vector<std::string>& key_frames() {
  static const std::vector<std::string> frames = {"torso",
                                                  "l_ankle",
                                                  "r_ankle",
                                                  "l_sole",
                                                  "r_sole",
                                                  "l_wrist",
                                                  "r_wrist",
                                                  "l_gripper",
                                                  "r_gripper",
                                                  "Head",
                                                  "LFsrFL_frame",
                                                  "LFsrFR_frame",
                                                  "LFsrRL_frame",
                                                  "LFsrRR_frame",
                                                  "RFsrFL_frame",
                                                  "RFsrFR_frame",
                                                  "RFsrRL_frame",
                                                  "RFsrRR_frame",
                                                  "ImuTorsoAccelerometer_frame",
                                                  "ImuTorsoGyrometer_frame"};
  return frames;
}

Eigen::Vector3d in_torso(const RobotModel& model, const std::string& link) {
  return (model.link_pose("torso").inverse() * model.link_pose(link)).translation();
}

// Writes text to a fresh file in a test's temporary directory.
fs::path write_temp(const std::string& test, const std::string& file, const std::string& text) {
  const fs::path path = testing::temp_dir(test) / file;
  std::ofstream(path) << text;
  return path;
}

// Our own URDF with one piece of text replaced; the replaced text must be there.
std::string nao_urdf_with(const std::string& from, const std::string& to) {
  std::string text = builtin_nao_urdf();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "robot/models/nao.urdf no longer contains: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The message of the InputError that loading `path` throws, or "" when it loads.
std::string load_error(const fs::path& path, const LoadOptions& options = {}) {
  try {
    load_urdf_file(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kFootBox = "<geometry><box size=\"0.157 0.088 0.025\"/></geometry>";

TEST(NaoModel, TotalMassIsThePublishedSumOfLinkMasses) {
  const RobotModel& model = builtin_nao_model();
  double sum_kg = 0.0;
  for (const auto& link : model.links) sum_kg += link.mass_kg;
  EXPECT_DOUBLE_EQ(model.total_mass_kg(), sum_kg);
  EXPECT_NEAR(sum_kg, kPublishedMassKg, 1e-3 * kPublishedMassKg);
}

TEST(NaoModel, OfficialModelHasThePublishedMassToo) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const RobotModel official = load_official(CollisionMode::kPrimitives);
  EXPECT_NEAR(official.total_mass_kg(), kPublishedMassKg, 1e-3 * kPublishedMassKg);
  EXPECT_NEAR(official.total_mass_kg(), builtin_nao_model().total_mass_kg(), 1e-3);
}

TEST(NaoModel, HasEveryJointOfTheTableAndTheKeyFrames) {
  const RobotModel& model = builtin_nao_model();
  for (const auto& info : joint_table()) {
    const auto j = model.find_joint(std::string(info.name));
    ASSERT_TRUE(j.has_value()) << info.name;
    EXPECT_EQ(model.joints[static_cast<std::size_t>(*j)].type, ModelJoint::Type::kRevolute)
        << info.name;
  }
  for (const auto& frame : key_frames()) EXPECT_TRUE(model.find_link(frame)) << frame;
}

TEST(NaoModel, OfficialModelHasTheSameJointAndFrameNames) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const RobotModel official = load_official(CollisionMode::kPrimitives);
  for (const auto& info : joint_table()) {
    EXPECT_TRUE(official.find_joint(std::string(info.name))) << info.name;
  }
  for (const auto& frame : key_frames()) EXPECT_TRUE(official.find_link(frame)) << frame;
}

TEST(NaoModel, RHipYawPitchMimicsLHipYawPitch) {
  const ModelJoint& r = builtin_nao_model().joint("RHipYawPitch");
  ASSERT_TRUE(r.mimic_of.has_value());
  EXPECT_EQ(*r.mimic_of, "LHipYawPitch");
  EXPECT_DOUBLE_EQ(r.mimic_multiplier, 1.0);
  EXPECT_DOUBLE_EQ(r.mimic_offset_rad, 0.0);
  EXPECT_NEAR(r.axis.norm(), 1.0, 1e-12);  // the published axis (0, .707107, .707107) normalised
}

TEST(NaoModel, SolesAtTheZeroPoseAreWhereThePublishedOffsetsPutThem) {
  const RobotModel& model = builtin_nao_model();
  const double sole_z = -(kHipOffsetZ_m + kThighLength_m + kTibiaLength_m + kFootHeight_m);
  const Eigen::Vector3d left = in_torso(model, "l_sole");
  const Eigen::Vector3d right = in_torso(model, "r_sole");
  EXPECT_NEAR((left - Eigen::Vector3d(0, kHipOffsetY_m, sole_z)).norm(), 0.0, 1e-9)
      << left.transpose();
  EXPECT_NEAR((right - Eigen::Vector3d(0, -kHipOffsetY_m, sole_z)).norm(), 0.0, 1e-9)
      << right.transpose();
  // Every joint frame has the torso's orientation at the zero pose.
  const Eigen::Matrix3d r_sole =
      (model.link_pose("torso").inverse() * model.link_pose("l_sole")).linear();
  EXPECT_TRUE(r_sole.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(NaoModel, BentKneeLowersTheSoleAsTheLegGeometrySays) {
  // Knee bent by q with the hip and ankle compensating: the sole rises by what the thigh and
  // tibia lose in height, and stays level.
  const RobotModel& model = builtin_nao_model();
  const double q = 0.8;
  const std::map<std::string, double> posture = {
      {"LHipPitch", -q / 2}, {"LKneePitch", q}, {"LAnklePitch", -q / 2}};
  const Eigen::Isometry3d sole =
      model.link_pose("torso").inverse() * model.link_pose("l_sole", posture);
  const double expected_z =
      -(kHipOffsetZ_m + (kThighLength_m + kTibiaLength_m) * std::cos(q / 2) + kFootHeight_m);
  const double expected_x = (kThighLength_m - kTibiaLength_m) * std::sin(q / 2);
  EXPECT_NEAR(sole.translation().z(), expected_z, 1e-9);
  EXPECT_NEAR(sole.translation().x(), expected_x, 1e-9);
  EXPECT_TRUE(sole.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-9));
}

TEST(NaoModel, KeyFramesAgreeWithTheOfficialModelAtTheZeroPose) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const RobotModel official = load_official(CollisionMode::kPrimitives);
  const RobotModel& ours = builtin_nao_model();
  for (const auto& frame : key_frames()) {
    const Eigen::Vector3d a = in_torso(ours, frame);
    const Eigen::Vector3d b = in_torso(official, frame);
    // The official RHand origin has z = -0.01213 where the left has the published
    // HandOffsetZ 12.31 mm; ours uses 12.31 mm on both sides.
    const double tolerance_m = frame == "r_gripper" ? 2e-4 : 1e-4;
    EXPECT_LT((a - b).norm(), tolerance_m)
        << frame << ": ours " << a.transpose() << ", official " << b.transpose();
  }
}

TEST(NaoModel, JointLimitsAreTheJointTable) {
  const RobotModel& model = builtin_nao_model();
  for (const auto& info : joint_table()) {
    const ModelJoint& j = model.joint(std::string(info.name));
    EXPECT_EQ(j.lower_rad, info.lower_rad) << info.name;
    EXPECT_EQ(j.upper_rad, info.upper_rad) << info.name;
    EXPECT_EQ(j.effort_nm, info.urdf_effort_nm) << info.name;
    EXPECT_EQ(j.velocity_radps, info.urdf_velocity_radps) << info.name;
  }
}

TEST(NaoModel, JointTableIsTheOfficialModelsLimits) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const RobotModel official = load_official(CollisionMode::kPrimitives);
  for (const auto& info : joint_table()) {
    const ModelJoint& j = official.joint(std::string(info.name));
    EXPECT_NEAR(j.lower_rad, info.lower_rad, 1e-9) << info.name;
    EXPECT_NEAR(j.upper_rad, info.upper_rad, 1e-9) << info.name;
    EXPECT_NEAR(j.effort_nm, info.urdf_effort_nm, 1e-9) << info.name;
    EXPECT_NEAR(j.velocity_radps, info.urdf_velocity_radps, 1e-9) << info.name;
  }
}

TEST(NaoModel, FeetCarryThePublishedSoleBox) {
  const RobotModel& model = builtin_nao_model();
  for (const std::string foot : {"l_ankle", "r_ankle"}) {
    const Link& link = model.link(foot);
    ASSERT_EQ(link.collisions.size(), 1u) << foot;
    const CollisionShape& box = link.collisions[0];
    EXPECT_EQ(box.kind, CollisionShape::Kind::kBox);
    EXPECT_NEAR(box.box_size_m.x(), 0.157, 1e-12);
    EXPECT_NEAR(box.box_size_m.y(), 0.088, 1e-12);
    // The box's underside is the sole plane.
    const double bottom_m = box.origin.translation().z() - 0.5 * box.box_size_m.z();
    EXPECT_NEAR(bottom_m, -kFootHeight_m, 1e-12) << foot;
  }
}

TEST(NaoModel, CheckedInUrdfIsWhatTheGeneratorWrites) {
  if (std::system("python3 --version >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 is not installed";
  }
  const fs::path out = testing::temp_dir("generator") / "nao.urdf";
  const std::string command = "cd '" + testing::source_dir().string() +
                              "' && python3 scripts/make-nao-urdf.py > '" + out.string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string generated = testing::read_file(out);
  const std::string checked_in =
      testing::read_file(testing::source_dir() / "robot/models/nao.urdf");
  EXPECT_FALSE(generated.empty());
  EXPECT_TRUE(generated == checked_in)
      << "robot/models/nao.urdf differs from what scripts/make-nao-urdf.py writes; re-run "
         "`scripts/make-nao-urdf.py > robot/models/nao.urdf`";
  EXPECT_TRUE(checked_in == builtin_nao_urdf()) << "the binary embeds a stale nao.urdf";
}

TEST(NaoModel, OfficialUrdfLoadsWithPrimitiveCollisions) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const RobotModel official = load_official(CollisionMode::kPrimitives);
  EXPECT_EQ(official.source, official_urdf().string());
  // The official shapes gave way to ours: the feet stand on our sole boxes.
  for (const std::string foot : {"l_ankle", "r_ankle"}) {
    const Link& link = official.link(foot);
    const Link& own = builtin_nao_model().link(foot);
    ASSERT_EQ(link.collisions.size(), own.collisions.size()) << foot;
    for (std::size_t k = 0; k < link.collisions.size(); ++k) {
      EXPECT_EQ(link.collisions[k].kind, own.collisions[k].kind) << foot;
      EXPECT_EQ(link.collisions[k].box_size_m, own.collisions[k].box_size_m) << foot;
    }
  }
  // The official FSR frames carry 10 mm pads 2.5 mm below the sole; with primitives they give
  // way to ours, which have none, so the robot stands on its sole boxes.
  for (const std::string fsr : {"LFsrFL_frame", "RFsrRR_frame"}) {
    EXPECT_TRUE(official.link(fsr).collisions.empty()) << fsr;
  }
}

TEST(NaoModel, OfficialUrdfWithoutItsMeshPackageNamesThePackage) {
  SKIP_WITHOUT_OFFICIAL_URDF();
  const std::string message = load_error(official_urdf());
  EXPECT_THAT(message, HasSubstr(official_urdf().string()));
  EXPECT_THAT(message, HasSubstr("unknown package 'nao_meshes'"));
  EXPECT_THAT(message, HasSubstr("--package-path"));
}

TEST(UrdfLoader, MalformedXmlNamesTheFile) {
  const std::string text = builtin_nao_urdf();
  const fs::path path = write_temp("malformed", "truncated.urdf", text.substr(0, text.size() / 2));
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("not a valid URDF"));
}

TEST(UrdfLoader, NotXmlAtAllNamesTheFile) {
  const fs::path path = write_temp("not-xml", "garbage.urdf", "this is not <xml");
  EXPECT_THAT(load_error(path), HasSubstr(path.string()));
}

TEST(UrdfLoader, MissingFileNamesTheFile) {
  const fs::path path = testing::temp_dir("missing-file") / "absent.urdf";
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr(": missing"));
}

TEST(UrdfLoader, MissingMeshNamesTheMeshAndTheLink) {
  const fs::path path = write_temp(
      "missing-mesh", "nao.urdf",
      nao_urdf_with(kFootBox, "<geometry><mesh filename=\"meshes/no_such_foot.stl\"/></geometry>"));
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("'l_ankle'"));
  EXPECT_THAT(message, HasSubstr("no_such_foot.stl"));
  EXPECT_THAT(message, HasSubstr("does not exist"));
}

TEST(UrdfLoader, MissingMeshIsFineWhenPrimitivesReplaceMeshes) {
  const fs::path path = write_temp(
      "missing-mesh-primitives", "nao.urdf",
      nao_urdf_with(kFootBox, "<geometry><mesh filename=\"meshes/no_such_foot.stl\"/></geometry>"));
  LoadOptions options;
  options.collision = CollisionMode::kPrimitives;
  const RobotModel model = load_urdf_file(path, options);
  ASSERT_EQ(model.link("l_ankle").collisions.size(), 1u);
  EXPECT_EQ(model.link("l_ankle").collisions[0].kind, CollisionShape::Kind::kBox);
}

TEST(UrdfLoader, NegativeMassNamesTheLink) {
  const fs::path path =
      write_temp("negative-mass", "nao.urdf",
                 nao_urdf_with("<mass value=\"0.38968\"/>", "<mass value=\"-0.38968\"/>"));
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("'LThigh'"));
  EXPECT_THAT(message, HasSubstr("mass"));
}

TEST(UrdfLoader, RevoluteJointWithoutLimitsNamesTheJoint) {
  const fs::path path =
      write_temp("no-limits", "nao.urdf",
                 nao_urdf_with("<limit lower=\"-0.0923279\" upper=\"2.11255\" effort=\"3.023\" "
                               "velocity=\"6.40239\"/>",
                               ""));
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("LKneePitch"));
  EXPECT_THAT(message, HasSubstr("limit"));
}

TEST(UrdfLoader, UnknownPackageNamesThePackageAndTheLink) {
  const fs::path path = write_temp(
      "unknown-package", "nao.urdf",
      nao_urdf_with(kFootBox,
                    "<geometry><mesh filename=\"package://no_such_pkg/foot.stl\"/></geometry>"));
  const std::string message = load_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("'l_ankle'"));
  EXPECT_THAT(message, HasSubstr("unknown package 'no_such_pkg'"));
}

TEST(UrdfLoader, PackagePathResolvesAMeshThroughAssimp) {
  // A tetrahedron in ASCII STL stands in for a package's collision mesh.
  const fs::path dir = testing::temp_dir("package-path");
  fs::create_directories(dir / "pkg/meshes");
  std::ofstream(dir / "pkg/meshes/foot.stl")
      << "solid foot\n"
         "facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0.1 0 0\n  vertex 0 0.1 0\n"
         " endloop\nendfacet\n"
         "facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 0.1 0 0\n  vertex 0 0 0.1\n"
         " endloop\nendfacet\n"
         "facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0.1 0\n  vertex 0 0 0.1\n"
         " endloop\nendfacet\n"
         "facet normal 1 1 1\n outer loop\n  vertex 0.1 0 0\n  vertex 0 0.1 0\n  vertex 0 0 0.1\n"
         " endloop\nendfacet\nendsolid foot\n";
  const fs::path path = dir / "nao.urdf";
  std::ofstream(path) << nao_urdf_with(
      kFootBox, "<geometry><mesh filename=\"package://my_meshes/meshes/foot.stl\"/></geometry>");
  LoadOptions options;
  options.package_paths = {parse_package_path("my_meshes=" + (dir / "pkg").string())};
  const RobotModel model = load_urdf_file(path, options);
  ASSERT_EQ(model.link("l_ankle").collisions.size(), 1u);
  const CollisionShape& hull = model.link("l_ankle").collisions[0];
  EXPECT_EQ(hull.kind, CollisionShape::Kind::kConvexHull);
  EXPECT_GE(hull.hull_points_m.size(), 4u);
}

TEST(UrdfLoader, BadPackagePathSpecIsAnInputError) {
  EXPECT_THROW(parse_package_path("no-equals-sign"), InputError);
  EXPECT_THROW(parse_package_path("=dir"), InputError);
  EXPECT_THROW(parse_package_path("name="), InputError);
}

}  // namespace
}  // namespace gaitcoach
