#include "sim/sim_config.hpp"

#include "robot/error.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

const char* sole_contact_name(SoleContact contact) {
  switch (contact) {
    case SoleContact::kCorners:
      return "corners";
    case SoleContact::kMultipoint:
      return "multipoint";
    case SoleContact::kBoxFloor:
      return "box-floor";
    case SoleContact::kPads:
      return "pads";
    case SoleContact::kLegacy:
      return "legacy";
  }
  return "pads";
}

SoleContact parse_sole_contact(const std::string& name, const std::string& where) {
  for (SoleContact c : {SoleContact::kCorners, SoleContact::kMultipoint, SoleContact::kBoxFloor,
                        SoleContact::kPads, SoleContact::kLegacy}) {
    if (name == sole_contact_name(c)) return c;
  }
  throw InputError(where + ": unknown sole contact '" + name +
                   "' (expected pads, multipoint, box-floor, corners or legacy)");
}

const char* servo_damping_name(ServoDamping damping) {
  return damping == ServoDamping::kImplicit ? "implicit" : "explicit";
}

ServoDamping parse_servo_damping(const std::string& name, const std::string& where) {
  for (ServoDamping d : {ServoDamping::kExplicit, ServoDamping::kImplicit}) {
    if (name == servo_damping_name(d)) return d;
  }
  throw InputError(where + ": unknown servo damping '" + name +
                   "' (expected explicit or implicit)");
}

const char* physics_name(Physics physics) {
  return physics == Physics::kMujoco ? "mujoco" : "bullet";
}

Physics parse_physics(const std::string& name, const std::string& where) {
  for (Physics p : {Physics::kBullet, Physics::kMujoco}) {
    if (name == physics_name(p)) return p;
  }
  throw InputError(where + ": unknown physics engine '" + name + "' (expected bullet or mujoco)");
}

}  // namespace gaitcoach::sim
