#include "sim/sole_geometry.hpp"

#include <algorithm>
#include <string>
#include "sim/uses.hpp"

namespace gaitcoach::sim {

FootGeometry locate_foot(const Articulation& art, const RobotModel& model, int f) {
  const char* ankles[2] = {"l_ankle", "r_ankle"};
  const char* soles[2] = {"l_sole", "r_sole"};
  const char* prefixes[2] = {"L", "R"};
  FootGeometry g;
  const auto ankle = art.locate(ankles[f]);
  g.body = ankle.first;
  g.ankle_in_body = ankle.second;
  g.sole_in_body = art.locate(soles[f]).second;
  const double sole_z = (g.ankle_in_body.inverse() * g.sole_in_body).translation().z();
  const Eigen::Isometry3d ankle0 = model.link_pose(ankles[f]);
  auto fsr_xy = [&](const std::string& corner, double dx, double dy) {
    const std::string name = std::string(prefixes[f]) + "Fsr" + corner + "_frame";
    if (!model.find_link(name)) return Eigen::Vector2d(dx, dy);
    const Eigen::Vector3d p = ankle0.inverse() * model.link_pose(name).translation();
    return Eigen::Vector2d(p.x(), p.y());
  };
  const double side = f == 0 ? 1.0 : -1.0;
  const Eigen::Vector2d fl = fsr_xy("FL", 0.07025, side > 0 ? 0.0299 : 0.0231);
  const Eigen::Vector2d fr = fsr_xy("FR", 0.07025, side > 0 ? -0.0231 : -0.0299);
  const Eigen::Vector2d rl = fsr_xy("RL", -0.03025, side > 0 ? 0.0299 : 0.0191);
  const Eigen::Vector2d rr = fsr_xy("RR", -0.02965, side > 0 ? -0.0191 : -0.0299);
  g.fsr_rect = {0.5 * (rl.x() + rr.x()), 0.5 * (fl.x() + fr.x()), 0.5 * (fr.y() + rr.y()),
                0.5 * (fl.y() + rl.y())};
  g.fsr_in_ankle[0] = Eigen::Vector3d(fl.x(), fl.y(), sole_z);
  g.fsr_in_ankle[1] = Eigen::Vector3d(fr.x(), fr.y(), sole_z);
  g.fsr_in_ankle[2] = Eigen::Vector3d(rl.x(), rl.y(), sole_z);
  g.fsr_in_ankle[3] = Eigen::Vector3d(rr.x(), rr.y(), sole_z);
  return g;
}

std::vector<CollisionShape> sole_shapes(const SoleConfig& sole, const FootGeometry& foot,
                                        const std::vector<CollisionShape>& shapes) {
  if (sole.contact != SoleContact::kPads) return shapes;
  const Eigen::Isometry3d& ankle = foot.ankle_in_body;
  const Eigen::Vector3d up_in_body = ankle.linear() * Eigen::Vector3d::UnitZ();
  const double c = sole.edge_clearance_m;
  std::vector<CollisionShape> out;
  for (CollisionShape s : shapes) {
    if (s.kind == CollisionShape::Kind::kBox) {
      s.box_size_m.z() = std::max(1e-3, s.box_size_m.z() - c);
      s.origin.pretranslate(0.5 * c * up_in_body);
    } else {
      s.origin.pretranslate(c * up_in_body);
    }
    out.push_back(std::move(s));
  }
  const auto& rect = foot.fsr_rect;
  const double sole_z = (ankle.inverse() * foot.sole_in_body).translation().z();
  auto at = [](double lo, double hi, int k, int n) {
    return n <= 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * k / (n - 1);
  };
  for (int i = 0; i < sole.pad_rows; ++i) {
    for (int j = 0; j < sole.pad_columns; ++j) {
      CollisionShape pad;
      pad.kind = CollisionShape::Kind::kSphere;
      pad.radius_m = sole.pad_radius_m;
      pad.origin = Eigen::Isometry3d::Identity();
      pad.origin.translation() = ankle * Eigen::Vector3d(at(rect[0], rect[1], i, sole.pad_rows),
                                                         at(rect[2], rect[3], j, sole.pad_columns),
                                                         sole_z + sole.pad_radius_m);
      out.push_back(std::move(pad));
    }
  }
  return out;
}

}  // namespace gaitcoach::sim
