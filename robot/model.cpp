#include "robot/model.hpp"

#include <numeric>

#include "robot/error.hpp"

namespace gaitcoach::robot {

std::optional<int> RobotModel::find_link(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::optional<int> RobotModel::find_joint(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

const Link& RobotModel::link(const std::string& link_name) const {
  const auto i = find_link(link_name);
  if (!i) throw InputError(source + ": the model has no link '" + link_name + "'");
  return links[static_cast<std::size_t>(*i)];
}

const ModelJoint& RobotModel::joint(const std::string& joint_name) const {
  const auto i = find_joint(joint_name);
  if (!i) throw InputError(source + ": the model has no joint '" + joint_name + "'");
  return joints[static_cast<std::size_t>(*i)];
}

double RobotModel::total_mass_kg() const {
  return std::accumulate(links.begin(), links.end(), 0.0,
                         [](double sum, const Link& l) { return sum + l.mass_kg; });
}

Eigen::Isometry3d RobotModel::link_pose(const std::string& link_name,
                                        const std::map<std::string, double>& positions) const {
  const auto value_of = [&](const ModelJoint& j) {
    if (j.mimic_of) {
      const auto it = positions.find(*j.mimic_of);
      const double leader = it == positions.end() ? 0.0 : it->second;
      return j.mimic_multiplier * leader + j.mimic_offset_rad;
    }
    const auto it = positions.find(j.name);
    return it == positions.end() ? 0.0 : it->second;
  };
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  int li = find_link(link_name).value_or(-1);
  if (li < 0) throw InputError(source + ": the model has no link '" + link_name + "'");
  while (links[static_cast<std::size_t>(li)].parent_joint >= 0) {
    const ModelJoint& j =
        joints[static_cast<std::size_t>(links[static_cast<std::size_t>(li)].parent_joint)];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const double q = j.type == ModelJoint::Type::kFixed ? 0.0 : value_of(j);
    if (j.type == ModelJoint::Type::kPrismatic) {
      motion.translation() = j.axis * q;
    } else if (j.type != ModelJoint::Type::kFixed) {
      motion.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
    }
    pose = j.origin * motion * pose;
    li = j.parent_link;
  }
  return pose;
}

}  // namespace gaitcoach::robot
