#include "sim/sim_config.hpp"

#include "robot/error.hpp"

namespace gaitcoach {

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
  }
  return "pads";
}

SoleContact parse_sole_contact(const std::string& name, const std::string& where) {
  for (SoleContact c : {SoleContact::kCorners, SoleContact::kMultipoint, SoleContact::kBoxFloor,
                        SoleContact::kPads}) {
    if (name == sole_contact_name(c)) return c;
  }
  throw InputError(where + ": unknown sole contact '" + name +
                   "' (expected corners, multipoint, box-floor or pads)");
}

}  // namespace gaitcoach
