#include "controller/evaluation/joint_perturbation.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "controller/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::controller {
namespace {

std::optional<double> finite_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string commanded_joint_names() {
  std::string names;
  for (const auto& info : joint_table()) {
    if (info.joint == RHipYawPitch) continue;
    names += (names.empty() ? "" : ", ") + std::string(info.name);
  }
  return names;
}

}  // namespace

JointPerturbation parse_joint_perturbation(const std::string& text) {
  const std::string expected = " (expected JOINT:DELTA_RAD@TIME_S, e.g. LHipPitch:0.05@1.0)";
  const auto colon = text.find(':');
  const auto at = text.rfind('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon) {
    throw InputError("--perturb: '" + text + "' lacks the ':' or the '@'" + expected);
  }
  const std::string name = text.substr(0, colon);
  const std::string delta = text.substr(colon + 1, at - colon - 1);
  const std::string time = text.substr(at + 1);
  if (name.empty()) throw InputError("--perturb: '" + text + "' names no joint" + expected);
  const auto joint = joint_by_name(name);
  if (!joint) {
    throw InputError("--perturb: unknown joint '" + name + "' in '" + text +
                     "' (the joints: " + commanded_joint_names() + ")");
  }
  if (*joint == RHipYawPitch) {
    throw InputError("--perturb: RHipYawPitch in '" + text +
                     "' is never commanded on its own (it follows LHipYawPitch's motor); perturb "
                     "LHipYawPitch instead");
  }
  JointPerturbation p;
  p.joint = *joint;
  const auto d = finite_number(delta);
  if (!d) {
    throw InputError("--perturb: the delta '" + delta + "' in '" + text +
                     "' is not a finite number of radians" + expected);
  }
  p.delta_rad = *d;
  const auto t = finite_number(time);
  if (!t || *t < 0) {
    throw InputError("--perturb: the time '" + time + "' in '" + text +
                     "' is not a finite number of seconds >= 0" + expected);
  }
  p.time_s = *t;
  return p;
}

nlohmann::ordered_json to_json(const JointPerturbation& p) {
  return {{"joint", std::string(joint_name(p.joint))},
          {"delta_rad", p.delta_rad},
          {"time_s", p.time_s}};
}

}  // namespace gaitcoach::controller
