// Loads a URDF (urdfdom) into gaitcoach's immutable RobotModel; collision meshes through assimp.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <charconv>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/io/text_file.hpp"
#include "robot/model.hpp"

namespace gaitcoach::robot {
namespace {

// urdfdom reports its parse errors through console_bridge; collect them so that the error we
// throw carries urdfdom's own words, and nothing is printed behind our back.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) {
      first_error = text;
    }
  }
  std::string first_error;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

// urdfdom (3.0) writes some of its error messages with console_bridge, passing text built from
// the file as the printf format: a '%' in an attribute ("%s", "%n") would make it read or write
// memory it does not own (AddressSanitizer saw "%]" reach the printf interceptor when fuzzing).
// XML comments never reach those messages; anywhere else a '%' is refused before urdfdom runs.
struct TextPosition {
  int line = 1;
};
std::optional<TextPosition> printf_directive_outside_comments(const std::string& xml) {
  TextPosition p;
  for (std::size_t i = 0; i < xml.size(); ++i) {
    if (xml.compare(i, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", i + 4);
      if (end == std::string::npos) return std::nullopt;  // unterminated: urdfdom refuses it
      p.line += static_cast<int>(std::count(xml.begin() + static_cast<std::ptrdiff_t>(i),
                                            xml.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
      i = end + 2;
      continue;
    }
    if (xml[i] == '\n') ++p.line;
    if (xml[i] == '%') return p;
  }
  return std::nullopt;
}

// urdfdom (3.0) does not refuse a mass or inertia it cannot read ("1.0\xb1", "nan", "inf"): the
// link loads with a made-up value (test_bad_input). Every such attribute must be a plain finite
// number; returns the first that is not, with its line.
std::optional<std::pair<int, std::string>> unreadable_inertial_number(const std::string& xml) {
  static const std::regex any_attribute(
      R"re(\b(value|ixx|ixy|ixz|iyy|iyz|izz)\s*=\s*["']([^"']*)["'])re");
  static const std::regex element(R"re(<(mass|inertia)\b[^>]*>)re");
  for (auto e = std::sregex_iterator(xml.begin(), xml.end(), element); e != std::sregex_iterator();
       ++e) {
    const std::string tag = e->str();
    for (auto a = std::sregex_iterator(tag.begin(), tag.end(), any_attribute);
         a != std::sregex_iterator(); ++a) {
      const std::string text = (*a)[2].str();
      double value = 0.0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
      if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() ||
          !std::isfinite(value)) {
        const int line =
            1 + static_cast<int>(std::count(xml.begin(), xml.begin() + e->position(), '\n'));
        return std::make_pair(line, (*e)[1].str() + " " + (*a)[1].str() + "=\"" + text + "\"");
      }
    }
  }
  return std::nullopt;
}

// The largest collision shape a robot's link can have: a bigger one is a corrupt file (and a
// Bullet world a few hundred metres wide loses its precision).
constexpr double kMaxSizeM = 100.0;

bool finite(const Eigen::Isometry3d& t) {
  return t.matrix().allFinite();
}

std::filesystem::path resolve_mesh(const std::string& uri, const std::string& source,
                                   const std::string& link_name,
                                   const std::filesystem::path& base_dir,
                                   const LoadOptions& options) {
  const std::string package_prefix = "package://";
  const std::string file_prefix = "file://";
  if (uri.rfind(package_prefix, 0) == 0) {
    const std::string rest = uri.substr(package_prefix.size());
    const auto slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const auto it = options.package_paths.find(package);
    if (it == options.package_paths.end()) {
      throw InputError(source + ": link '" + link_name + "' uses mesh '" + uri +
                       "' from unknown package '" + package + "' (give --package-path " + package +
                       "=DIR, or --collision primitives)");
    }
    return slash == std::string::npos ? it->second : it->second / rest.substr(slash + 1);
  }
  if (uri.rfind(file_prefix, 0) == 0) return uri.substr(file_prefix.size());
  const std::filesystem::path p(uri);
  return p.is_absolute() ? p : base_dir / p;
}

void collect_vertices(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
                      const Eigen::Vector3d& scale, std::vector<Eigen::Vector3d>& out) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = transform * mesh->mVertices[v];
      out.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    collect_vertices(scene, node->mChildren[c], transform, scale, out);
  }
}

std::vector<Eigen::Vector3d> load_mesh_points(const std::filesystem::path& file,
                                              const Eigen::Vector3d& scale,
                                              const std::string& source,
                                              const std::string& link_name) {
  if (std::error_code ignored; !std::filesystem::exists(file, ignored)) {
    throw InputError(source + ": link '" + link_name + "': collision mesh '" + file.string() +
                     "' does not exist (use --collision primitives to replace meshes)");
  }
  // A directory, a device or a pipe is no mesh, and reading one may never end.
  if (std::error_code ignored; !std::filesystem::is_regular_file(file, ignored)) {
    throw InputError(source + ": link '" + link_name + "': collision mesh '" + file.string() +
                     "' is not a regular file");
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(source + ": link '" + link_name + "': cannot read collision mesh '" +
                     file.string() + "': " + importer.GetErrorString());
  }
  std::vector<Eigen::Vector3d> points;
  collect_vertices(scene, scene->mRootNode, aiMatrix4x4(), scale, points);
  if (points.size() < 4) {
    throw InputError(source + ": link '" + link_name + "': collision mesh '" + file.string() +
                     "' has fewer than 4 vertices");
  }
  return points;
}

CollisionShape convert_geometry(const urdf::Geometry& geometry, const urdf::Pose& origin,
                                const std::string& source, const std::string& link_name,
                                const std::filesystem::path& base_dir, const LoadOptions& options) {
  CollisionShape shape;
  shape.origin = to_isometry(origin);
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(geometry);
      shape.kind = CollisionShape::Kind::kBox;
      shape.box_size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      if (!(shape.box_size_m.array() > 0).all() || !(shape.box_size_m.array() <= kMaxSizeM).all()) {
        throw InputError(source + ": link '" + link_name +
                         "': box collision size must be > 0 and at most 100 m");
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      shape.kind = CollisionShape::Kind::kSphere;
      shape.radius_m = static_cast<const urdf::Sphere&>(geometry).radius;
      if (!(shape.radius_m > 0 && shape.radius_m <= kMaxSizeM)) {
        throw InputError(source + ": link '" + link_name +
                         "': sphere radius must be > 0 and at most 100 m");
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      shape.kind = CollisionShape::Kind::kCylinder;
      shape.radius_m = cylinder.radius;
      shape.length_m = cylinder.length;
      if (!(shape.radius_m > 0 && shape.length_m > 0 && shape.radius_m <= kMaxSizeM &&
            shape.length_m <= kMaxSizeM)) {
        throw InputError(source + ": link '" + link_name +
                         "': cylinder radius and length must be > 0 and at most 100 m");
      }
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      shape.kind = CollisionShape::Kind::kConvexHull;
      const auto file = resolve_mesh(mesh.filename, source, link_name, base_dir, options);
      shape.hull_points_m = load_mesh_points(
          file, Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z), source, link_name);
      break;
    }
  }
  return shape;
}

// gaitcoach's own model names its capsules in the collision element's name attribute
// ("capsule"): URDF has no capsule, so a cylinder so named is read as a capsule of that
// radius whose total length is the cylinder's length.
void apply_capsule_convention(const urdf::Collision& collision, CollisionShape& shape) {
  if (shape.kind == CollisionShape::Kind::kCylinder && collision.name == "capsule") {
    shape.kind = CollisionShape::Kind::kCapsule;
    shape.length_m = std::max(0.0, shape.length_m - 2.0 * shape.radius_m);
  }
}

}  // namespace

std::pair<std::string, std::filesystem::path> parse_package_path(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
    throw InputError("--package-path expects NAME=DIR, got '" + spec + "'");
  }
  return {spec.substr(0, eq), std::filesystem::path(spec.substr(eq + 1))};
}

RobotModel load_urdf_file(const std::filesystem::path& path, const LoadOptions& options) {
  return load_urdf_string(read_text_file(path), path.string(), path.parent_path(), options);
}

RobotModel load_urdf_string(const std::string& xml, const std::string& source_name,
                            const std::filesystem::path& base_dir, const LoadOptions& options) {
  if (const auto at = printf_directive_outside_comments(xml)) {
    throw InputError(source_name + ": line " + std::to_string(at->line) +
                     ": a '%' outside a comment; urdfdom would take it as a printf format in its "
                     "error messages, so it is refused (a URDF needs none)");
  }
  if (const auto bad = unreadable_inertial_number(xml)) {
    throw InputError(source_name + ": line " + std::to_string(bad->first) + ": " + bad->second +
                     " is not a finite number");
  }
  urdf::ModelInterfaceSharedPtr parsed;
  {
    static std::mutex console_mutex;  // console_bridge's handler is process-global
    std::lock_guard lock(console_mutex);
    CollectingHandler handler;
    console_bridge::useOutputHandler(&handler);
    parsed = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!parsed) {
      std::string why = handler.first_error;
      std::replace_if(
          why.begin(), why.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
      throw InputError(source_name + ": not a valid URDF" +
                       (why.empty() ? std::string() : ": " + why));
    }
  }
  if (!parsed->getRoot()) throw InputError(source_name + ": URDF has no root link");

  RobotModel model;
  model.name = parsed->getName();
  model.source = source_name;

  // Links in depth-first order from the root, so that a parent always precedes its children.
  std::vector<urdf::LinkConstSharedPtr> order;
  std::vector<urdf::LinkConstSharedPtr> stack{parsed->getRoot()};
  while (!stack.empty()) {
    auto link = stack.back();
    stack.pop_back();
    order.push_back(link);
    for (auto it = link->child_links.rbegin(); it != link->child_links.rend(); ++it) {
      stack.push_back(*it);
    }
  }
  std::map<std::string, int> link_index;
  for (const auto& link : order) {
    link_index[link->name] = static_cast<int>(model.links.size());
    Link out;
    out.name = link->name;
    if (link->inertial) {
      const auto& in = *link->inertial;
      // At most a tonne: a humanoid's link is far lighter, and a huge mass is a corrupt file.
      if (!std::isfinite(in.mass) || in.mass < 0 || in.mass > 1000.0) {
        throw InputError(source_name + ": link '" + link->name + "' has mass " +
                         format_number(in.mass) +
                         " kg; a mass must be finite, >= 0 and at most "
                         "1000 kg");
      }
      out.mass_kg = in.mass;
      Eigen::Matrix3d inertia;
      inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Isometry3d frame = to_isometry(in.origin);
      if (!inertia.allFinite() || !finite(frame)) {
        throw InputError(source_name + ": link '" + link->name + "' has a non-finite inertial");
      }
      out.com_m = frame.translation();
      out.inertia_kgm2 = frame.linear() * inertia * frame.linear().transpose();
      if (out.mass_kg > 0) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(out.inertia_kgm2);
        if (eig.eigenvalues().minCoeff() < 0) {
          throw InputError(source_name + ": link '" + link->name +
                           "' has an inertia tensor that is not positive semi-definite");
        }
      }
    }
    // With primitives, a link that gaitcoach's model also has takes our shapes in place of all
    // of its own (the official model's 1 cm FSR pads reach 2.5 mm below the sole: the robot
    // would stand on eight pads instead of two soles); any other link keeps its primitives and
    // loses only its meshes.
    const bool replaced = options.collision == CollisionMode::kPrimitives &&
                          builtin_nao_model().find_link(link->name).has_value();
    for (const auto& collision : link->collision_array) {
      if (!collision || !collision->geometry) continue;
      if (replaced || (options.collision == CollisionMode::kPrimitives &&
                       collision->geometry->type == urdf::Geometry::MESH)) {
        continue;  // replaced below by gaitcoach's primitives for this link
      }
      auto shape = convert_geometry(*collision->geometry, collision->origin, source_name,
                                    link->name, base_dir, options);
      apply_capsule_convention(*collision, shape);
      out.collisions.push_back(std::move(shape));
    }
    model.links.push_back(std::move(out));
  }

  if (options.collision == CollisionMode::kPrimitives) {
    // The model's shapes give way to our primitive shapes of the link of the same name.
    const RobotModel& ours = builtin_nao_model();
    for (const auto& link : order) {
      if (const auto own = ours.find_link(link->name)) {
        auto& target = model.links[static_cast<std::size_t>(link_index[link->name])].collisions;
        const auto& shapes = ours.links[static_cast<std::size_t>(*own)].collisions;
        target.insert(target.end(), shapes.begin(), shapes.end());
      }
    }
  }

  for (const auto& link : order) {
    if (!link->parent_joint) continue;
    const auto& j = *link->parent_joint;
    ModelJoint out;
    out.name = j.name;
    out.parent_link = link_index.at(j.parent_link_name);
    out.child_link = link_index.at(j.child_link_name);
    out.origin = to_isometry(j.parent_to_joint_origin_transform);
    if (!finite(out.origin)) {
      throw InputError(source_name + ": joint '" + j.name + "' has a non-finite origin");
    }
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        out.type = ModelJoint::Type::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        out.type = ModelJoint::Type::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        out.type = ModelJoint::Type::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        out.type = ModelJoint::Type::kFixed;
        break;
      default:
        throw InputError(source_name + ": joint '" + j.name +
                         "' has a type gaitcoach does not simulate (floating or planar)");
    }
    if (out.type != ModelJoint::Type::kFixed) {
      Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) {
        throw InputError(source_name + ": joint '" + j.name + "' has a zero or invalid axis");
      }
      out.axis = axis.normalized();  // the V50 HipYawPitch axes are not unit length
    }
    if (out.type == ModelJoint::Type::kRevolute || out.type == ModelJoint::Type::kPrismatic) {
      if (!j.limits) {
        throw InputError(source_name + ": joint '" + j.name + "' has no <limit> element");
      }
      out.lower_rad = j.limits->lower;
      out.upper_rad = j.limits->upper;
      out.effort_nm = j.limits->effort;
      out.velocity_radps = j.limits->velocity;
      if (!(out.lower_rad <= out.upper_rad) || !(out.effort_nm >= 0) ||
          !(out.velocity_radps >= 0)) {
        throw InputError(source_name + ": joint '" + j.name +
                         "' has invalid limits (need lower <= upper, effort and velocity >= 0)");
      }
    } else if (j.limits) {
      out.effort_nm = j.limits->effort;
      out.velocity_radps = j.limits->velocity;
    }
    if (j.mimic) {
      out.mimic_of = j.mimic->joint_name;
      out.mimic_multiplier = j.mimic->multiplier;
      out.mimic_offset_rad = j.mimic->offset;
    }
    const int index = static_cast<int>(model.joints.size());
    model.links[static_cast<std::size_t>(out.child_link)].parent_joint = index;
    model.links[static_cast<std::size_t>(out.parent_link)].child_joints.push_back(index);
    model.joints.push_back(std::move(out));
  }
  for (const auto& joint : model.joints) {
    if (joint.mimic_of && !model.find_joint(*joint.mimic_of)) {
      throw InputError(source_name + ": joint '" + joint.name + "' mimics unknown joint '" +
                       *joint.mimic_of + "'");
    }
  }
  return model;
}

}  // namespace gaitcoach::robot
