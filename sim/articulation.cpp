#include "sim/articulation.hpp"

#include <Eigen/Eigenvalues>
#include <functional>

#include "robot/error.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

constexpr double kNegligibleMassKg = 1e-3;

bool moves(const ModelJoint& j) {
  return j.type != ModelJoint::Type::kFixed;
}

}  // namespace

std::pair<int, Eigen::Isometry3d> Articulation::locate(const std::string& link) const {
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    for (const auto& [name, pose] : bodies[b].links) {
      if (name == link) return {static_cast<int>(b), pose};
    }
  }
  throw InputError("the simulated model has no link '" + link + "'");
}

Articulation build_articulation(const RobotModel& model, const JointArray<double>& armature_kgm2) {
  const std::size_t n = model.links.size();
  std::vector<double> subtree_mass(n, 0.0);
  for (std::size_t i = n; i-- > 0;) {  // children come after parents
    subtree_mass[i] += model.links[i].mass_kg;
    const int pj = model.links[i].parent_joint;
    if (pj >= 0) {
      subtree_mass[static_cast<std::size_t>(
          model.joints[static_cast<std::size_t>(pj)].parent_link)] += subtree_mass[i];
    }
  }

  Articulation art;
  std::vector<int> body_of_link(n, -1);
  std::vector<Eigen::Isometry3d> link_in_body(n, Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < n; ++i) {
    const Link& link = model.links[i];
    const int pj = link.parent_joint;
    const bool new_body = pj < 0 || (moves(model.joints[static_cast<std::size_t>(pj)]) &&
                                     subtree_mass[i] >= kNegligibleMassKg);
    if (new_body) {
      SimBody body;
      body.owner_link = link.name;
      if (pj >= 0) {
        const ModelJoint& j = model.joints[static_cast<std::size_t>(pj)];
        const auto parent = static_cast<std::size_t>(j.parent_link);
        body.parent_body = body_of_link[parent];
        body.model_joint = pj;
        body.parent_to_joint = link_in_body[parent] * j.origin;
        body.axis = j.axis;
      }
      body_of_link[i] = static_cast<int>(art.bodies.size());
      art.bodies.push_back(std::move(body));
    } else {
      const ModelJoint& j = model.joints[static_cast<std::size_t>(pj)];
      const auto parent = static_cast<std::size_t>(j.parent_link);
      body_of_link[i] = body_of_link[parent];
      link_in_body[i] = link_in_body[parent] * j.origin;
    }
    SimBody& body = art.bodies[static_cast<std::size_t>(body_of_link[i])];
    body.links.emplace_back(link.name, link_in_body[i]);
    for (const auto& shape : link.collisions) {
      CollisionShape s = shape;
      s.origin = link_in_body[i] * shape.origin;
      body.shapes.push_back(std::move(s));
    }
  }

  // Composite mass properties per body, then the principal frame.
  const auto nb = art.bodies.size();
  std::vector<Eigen::Vector3d> com(nb, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> inertia(nb, Eigen::Matrix3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = static_cast<std::size_t>(body_of_link[i]);
    art.bodies[b].mass_kg += model.links[i].mass_kg;
    com[b] += model.links[i].mass_kg * (link_in_body[i] * model.links[i].com_m);
  }
  for (std::size_t b = 0; b < nb; ++b) {
    if (art.bodies[b].mass_kg > 0) com[b] /= art.bodies[b].mass_kg;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Link& link = model.links[i];
    if (link.mass_kg <= 0) continue;
    const auto b = static_cast<std::size_t>(body_of_link[i]);
    const Eigen::Matrix3d r = link_in_body[i].linear();
    const Eigen::Vector3d d = link_in_body[i] * link.com_m - com[b];
    inertia[b] +=
        r * link.inertia_kgm2 * r.transpose() +
        link.mass_kg * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }

  for (const auto& info : joint_table()) {
    art.body_of_joint[info.joint] = -1;
    const auto mj = model.find_joint(std::string(info.name));
    if (!mj) continue;
    for (std::size_t b = 0; b < nb; ++b) {
      if (art.bodies[b].model_joint == *mj) art.body_of_joint[info.joint] = static_cast<int>(b);
    }
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const int mj = art.bodies[b].model_joint;
    if (mj >= 0 && model.joints[static_cast<std::size_t>(mj)].mimic_of) {
      const auto leader = model.find_joint(*model.joints[static_cast<std::size_t>(mj)].mimic_of);
      for (std::size_t a = 0; a < nb; ++a) {
        if (leader && art.bodies[a].model_joint == *leader) {
          art.mimic_follower_body = static_cast<int>(b);
          art.mimic_leader_body = static_cast<int>(a);
        }
      }
    }
  }

  // Reflected rotor inertia about the joint axis, in the body frame.
  for (const auto& info : joint_table()) {
    const int b = art.body_of_joint[info.joint];
    if (b < 0) continue;
    const Eigen::Vector3d& axis = art.bodies[static_cast<std::size_t>(b)].axis;
    inertia[static_cast<std::size_t>(b)] += armature_kgm2[info.joint] * axis * axis.transpose();
  }

  for (std::size_t b = 0; b < nb; ++b) {
    SimBody& body = art.bodies[b];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia[b]);
    Eigen::Matrix3d rot = eig.eigenvectors();
    if (rot.determinant() < 0) rot.col(2) = -rot.col(2);
    Eigen::Vector3d principal = eig.eigenvalues().cwiseMax(1e-7);
    if (body.mass_kg <= 0) {
      // A body of only massless links (a model whose root is a bare frame with nothing merged
      // into it): give it a token mass so that Featherstone stays well-posed.
      body.mass_kg = 1e-3;
      principal = Eigen::Vector3d::Constant(1e-7);
      rot.setIdentity();
    }
    body.principal_inertia_kgm2 = principal;
    body.body_to_com.linear() = rot;
    body.body_to_com.translation() = com[b];
  }

  // Effective inertia of each joint: everything it moves, about its axis, at q = 0.
  std::vector<Eigen::Isometry3d> world(nb, Eigen::Isometry3d::Identity());
  for (std::size_t b = 1; b < nb; ++b) {
    world[b] =
        world[static_cast<std::size_t>(art.bodies[b].parent_body)] * art.bodies[b].parent_to_joint;
  }
  const std::function<bool(std::size_t, std::size_t)> descends = [&](std::size_t d, std::size_t a) {
    for (int p = static_cast<int>(d); p >= 0;
         p = art.bodies[static_cast<std::size_t>(p)].parent_body) {
      if (static_cast<std::size_t>(p) == a) return true;
    }
    return false;
  };
  for (std::size_t b = 1; b < nb; ++b) {
    const Eigen::Vector3d axis_w = world[b].linear() * art.bodies[b].axis;
    const Eigen::Vector3d origin_w = world[b].translation();
    double total = 0.0;
    for (std::size_t d = b; d < nb; ++d) {
      if (!descends(d, b)) continue;
      const SimBody& body = art.bodies[d];
      const Eigen::Isometry3d com_w = world[d] * body.body_to_com;
      const Eigen::Matrix3d i_w =
          com_w.linear() * body.principal_inertia_kgm2.asDiagonal() * com_w.linear().transpose();
      const Eigen::Vector3d r = com_w.translation() - origin_w;
      const Eigen::Vector3d perp = r - r.dot(axis_w) * axis_w;
      const double about_axis = axis_w.dot(i_w * axis_w) + body.mass_kg * perp.squaredNorm();
      if (d == b) art.bodies[b].link_inertia_kgm2 = about_axis;
      total += about_axis;
    }
    art.bodies[b].effective_inertia_kgm2 = total;
  }
  return art;
}

}  // namespace gaitcoach::sim
