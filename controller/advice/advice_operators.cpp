#include "controller/advice/advice_operators.hpp"

#include <cmath>

#include "controller/uses.hpp"
#include "controller/walk/gait_common.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::controller {
namespace {

void require_cycle(const WalkCycle& cycle, const Advice& a) {
  if (cycle.T() == 0) throw InputError(a.text() + ": the walk cycle is empty");
}

}  // namespace

std::string Advice::text() const {
  return std::string(name()) + "(" + format_number(value) +
         (unit().empty() ? "" : " " + std::string(unit())) + ")";
}

std::string_view Advice::name() const {
  switch (op) {
    case AdviceOperator::kScaleSwing:
      return "ScaleSwing";
    case AdviceOperator::kChangeFeetDistance:
      return "ChangeFeetDistance";
    case AdviceOperator::kSetArms:
      return "SetArms";
  }
  return "?";
}

std::string_view Advice::unit() const {
  switch (op) {
    case AdviceOperator::kScaleSwing:
      return "";
    case AdviceOperator::kChangeFeetDistance:
      return "mm";
    case AdviceOperator::kSetArms:
      return "rad";
  }
  return "";
}

Advice ScaleSwing(double f) {
  return {AdviceOperator::kScaleSwing, f};
}
Advice ChangeFeetDistance(double d_mm) {
  return {AdviceOperator::kChangeFeetDistance, d_mm};
}
Advice SetArms(double angle_rad) {
  return {AdviceOperator::kSetArms, angle_rad};
}

void check_advice(const Advice& a) {
  const double v = a.value;
  switch (a.op) {
    case AdviceOperator::kScaleSwing:
      if (!(v >= 0.0 && v <= 1.0)) {
        throw InputError(a.text() + ": the swing factor f must be in [0, 1]");
      }
      return;
    case AdviceOperator::kChangeFeetDistance:
      if (!(std::abs(v) <= kMaxFeetDistanceChange_mm)) {
        throw InputError(a.text() + ": d must be a finite number of millimetres within +-" +
                         format_number(kMaxFeetDistanceChange_mm));
      }
      return;
    case AdviceOperator::kSetArms:
      if (!(std::abs(v) <= M_PI)) {
        throw InputError(a.text() + ": the arm angle must be finite and within +-pi rad");
      }
      return;
  }
  throw InputError("advice with an unknown operator");
}

WalkCycle scale_swing(const WalkCycle& cycle, double f) {
  const Advice a = ScaleSwing(f);
  check_advice(a);
  require_cycle(cycle, a);
  WalkCycle out = cycle;
  for (Joint j : {LHipRoll, RHipRoll}) {
    double mean = 0.0;
    for (const auto& q : cycle.commands) mean += q[j];
    mean /= cycle.T();
    for (auto& q : out.commands) q[j] = mean + f * (q[j] - mean);
  }
  return out;
}

WalkCycle change_feet_distance(const NaoKinematics& kinematics, const WalkCycle& cycle,
                               double d_mm) {
  const Advice a = ChangeFeetDistance(d_mm);
  check_advice(a);
  require_cycle(cycle, a);
  WalkCycle out = cycle;
  FootCorrection outward;
  outward.left_y_mm = d_mm / 2;
  outward.right_y_mm = -d_mm / 2;
  for (auto& q : out.commands) q = apply_foot_correction(kinematics, q, outward);
  return out;
}

WalkCycle set_arms(const WalkCycle& cycle, double angle_rad) {
  const Advice a = SetArms(angle_rad);
  check_advice(a);
  require_cycle(cycle, a);
  WalkCycle out = cycle;
  for (auto& q : out.commands) {
    q[LShoulderRoll] = clamp_to_limits(LShoulderRoll, q[LShoulderRoll] + angle_rad);
    q[RShoulderRoll] = clamp_to_limits(RShoulderRoll, q[RShoulderRoll] - angle_rad);
  }
  return out;
}

WalkCycle apply(const NaoKinematics& kinematics, const WalkCycle& cycle, const Advice& advice) {
  switch (advice.op) {
    case AdviceOperator::kScaleSwing:
      return scale_swing(cycle, advice.value);
    case AdviceOperator::kChangeFeetDistance:
      return change_feet_distance(kinematics, cycle, advice.value);
    case AdviceOperator::kSetArms:
      return set_arms(cycle, advice.value);
  }
  throw InputError("advice with an unknown operator");
}

WalkCycle apply(const WalkCycle& cycle, const Advice& advice) {
  return apply(nao_kinematics(), cycle, advice);
}

WalkCycle apply_all(const NaoKinematics& kinematics, const WalkCycle& cycle,
                    const std::vector<Advice>& advice) {
  WalkCycle out = cycle;
  for (const Advice& a : advice) out = apply(kinematics, out, a);
  return out;
}

WalkCycle apply_all(const WalkCycle& cycle, const std::vector<Advice>& advice) {
  return apply_all(nao_kinematics(), cycle, advice);
}

nlohmann::json to_json(const Advice& advice) {
  nlohmann::ordered_json j;
  j["operator"] = std::string(advice.name());
  j["value"] = advice.value;
  j["unit"] = std::string(advice.unit());
  return j;
}

nlohmann::json to_json(const std::vector<Advice>& advice) {
  nlohmann::json list = nlohmann::json::array();
  for (const Advice& a : advice) list.push_back(to_json(a));
  return list;
}

Advice advice_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("operator") || !j["operator"].is_string()) {
    throw InputError(where + ": advice needs a string \"operator\"");
  }
  const std::string name = j["operator"].get<std::string>();
  Advice a;
  if (name == "ScaleSwing") {
    a.op = AdviceOperator::kScaleSwing;
  } else if (name == "ChangeFeetDistance") {
    a.op = AdviceOperator::kChangeFeetDistance;
  } else if (name == "SetArms") {
    a.op = AdviceOperator::kSetArms;
  } else {
    throw InputError(where + ": unknown advice operator '" + name +
                     "' (expected ScaleSwing, ChangeFeetDistance or SetArms)");
  }
  if (!j.contains("value") || !j["value"].is_number()) {
    throw InputError(where + ": " + name + " needs a numeric \"value\"");
  }
  a.value = j["value"].get<double>();
  try {
    check_advice(a);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return a;
}

std::vector<Advice> advice_list_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array()) throw InputError(where + ": expected a JSON array of advice");
  std::vector<Advice> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    out.push_back(advice_from_json(j[i], where + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace gaitcoach::controller
