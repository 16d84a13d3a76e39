#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "robot/joints.hpp"
#include "robot/model.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// A RobotModel reduced to what Featherstone simulates: rigid bodies joined by actuated joints.
// Fixed joints are merged into their parent body (the official model's 36 sensor frames and its
// massless base_link), and so are moving joints whose child subtree weighs less than a gram
// (the official model's finger links, our massless grippers). Each body's frame for Bullet is
// its principal centre-of-mass frame: Bullet wants a diagonal inertia.
struct SimBody {
  std::string owner_link;  // the model link whose frame is the body frame
  int parent_body = -1;    // -1 for the base
  int model_joint = -1;    // the joint into this body, -1 for the base
  double mass_kg = 0.0;
  Eigen::Vector3d principal_inertia_kgm2 = Eigen::Vector3d::Zero();
  Eigen::Isometry3d body_to_com = Eigen::Isometry3d::Identity();  // COM principal frame in body
  // The joint's frame at q = 0 in the parent body frame, and its axis in this body's frame.
  Eigen::Isometry3d parent_to_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double effective_inertia_kgm2 = 0.0;  // subtree inertia about the axis at q = 0, with armature
  double link_inertia_kgm2 = 0.0;       // this body alone about its joint's axis, with armature
  std::vector<CollisionShape> shapes;   // in the body frame
  std::vector<std::pair<std::string, Eigen::Isometry3d>> links;  // merged links, in body frame
};

struct Articulation {
  std::vector<SimBody> bodies;      // parents before children; bodies[0] is the base
  JointArray<int> body_of_joint{};  // the body each Nao joint moves, -1 when not simulated
  int mimic_follower_body = -1;     // RHipYawPitch's body, coupled to LHipYawPitch
  int mimic_leader_body = -1;
  // The body carrying a model link, and the link's pose in that body's frame.
  std::pair<int, Eigen::Isometry3d> locate(const std::string& link) const;
};

// armature(joint) is the reflected rotor inertia added about each joint's axis.
Articulation build_articulation(const RobotModel& model, const JointArray<double>& armature_kgm2);

}  // namespace gaitcoach::sim
