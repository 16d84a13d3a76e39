#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gaitcoach::robot {

// A collision shape in its link's frame. Boxes give full extents; capsules and cylinders lie
// along their local z axis; meshes arrive as the points of their convex hull, already scaled.
struct CollisionShape {
  enum class Kind { kBox, kSphere, kCylinder, kCapsule, kConvexHull };
  Kind kind = Kind::kBox;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  double length_m = 0.0;  // cylinder length, or capsule length between the cap centres
  std::vector<Eigen::Vector3d> hull_points_m;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

struct Link {
  std::string name;
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  // in the link frame
  // About the centre of mass, in the link frame's axes (the URDF's inertial rotation applied).
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();
  std::vector<CollisionShape> collisions;
  int parent_joint = -1;  // -1 for the root
  std::vector<int> child_joints;
};

struct ModelJoint {
  enum class Type { kRevolute, kContinuous, kPrismatic, kFixed };
  std::string name;
  Type type = Type::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit length, in the child frame
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double effort_nm = 0.0;
  double velocity_radps = 0.0;
  std::optional<std::string> mimic_of;
  double mimic_multiplier = 1.0;
  double mimic_offset_rad = 0.0;
};

enum class CollisionMode {
  kModel,  // the URDF's own collision geometry (meshes load through assimp)
  // gaitcoach's primitive shapes, by link name, in place of all collision geometry of the links
  // our model has, and in place of collision meshes elsewhere
  kPrimitives,
};

struct LoadOptions {
  // package://NAME/... resolves to DIR/...
  std::map<std::string, std::filesystem::path> package_paths;
  CollisionMode collision = CollisionMode::kModel;
};

// A robot model as parsed once from a URDF. Immutable after loading, so parallel trials share it
// (the model/data split of MuJoCo and Pinocchio).
class RobotModel {
 public:
  std::string name;
  std::string source;  // file path, or "builtin:nao.urdf"
  std::vector<Link> links;
  std::vector<ModelJoint> joints;
  int root_link = 0;

  std::optional<int> find_link(const std::string& link_name) const;
  std::optional<int> find_joint(const std::string& joint_name) const;
  const Link& link(const std::string& link_name) const;  // throws InputError when missing
  const ModelJoint& joint(const std::string& joint_name) const;
  double total_mass_kg() const;
  // Pose of a link in the root frame at the given joint positions (by joint name; joints not
  // given stay at 0; mimic joints follow their leader).
  Eigen::Isometry3d link_pose(const std::string& link_name,
                              const std::map<std::string, double>& joint_positions_rad = {}) const;
};

// Loads a URDF file. Bad input (malformed XML, a missing mesh, a negative mass, a revolute
// joint without limits, an unknown package) throws InputError naming the file and the element.
RobotModel load_urdf_file(const std::filesystem::path& path, const LoadOptions& options = {});
RobotModel load_urdf_string(const std::string& xml, const std::string& source_name,
                            const std::filesystem::path& base_dir, const LoadOptions& options = {});

// gaitcoach's own Nao H25 V5 model (robot/models/nao.urdf), compiled into the binary.
const std::string& builtin_nao_urdf();
const RobotModel& builtin_nao_model();

// Parses "NAME=DIR" as given to --package-path.
std::pair<std::string, std::filesystem::path> parse_package_path(const std::string& spec);

}  // namespace gaitcoach::robot
