#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::controller {

// Phase 2 of the RoboCup paper (Section 2.3): advice operators, A-OPI's language between the
// teacher and the walk cycle. Each is a pure function WalkCycle -> WalkCycle; a piece of advice
// is the operator and its value, so that what the teacher said can be logged and replayed.
enum class AdviceOperator { kScaleSwing, kChangeFeetDistance, kSetArms };

struct Advice {
  AdviceOperator op = AdviceOperator::kScaleSwing;
  // ScaleSwing: the factor f in [0, 1]; ChangeFeetDistance: d in mm; SetArms: angle in rad.
  double value = 1.0;

  std::string_view name() const;  // "ScaleSwing", "ChangeFeetDistance", "SetArms"
  std::string_view unit() const;  // "", "mm", "rad"
  // As the paper writes it: "ScaleSwing(0.8)", "ChangeFeetDistance(20 mm)".
  std::string text() const;
};

// The paper's spelling, for advice written as the paper writes it: apply(wc, ScaleSwing(0.8)).
// The value is checked when the advice is applied (or read from JSON), not here.
Advice ScaleSwing(double f);
Advice ChangeFeetDistance(double d_mm);
Advice SetArms(double angle_rad);

// ScaleSwing(f): the hip roll joints (LHipRoll, RHipRoll) make the lateral swing; each one's
// deviation from its own mean over the cycle is scaled by f. Scaling about the mean rather than
// about zero keeps whatever constant roll the cycle holds (a stance width, a lean), so f = 0
// removes the swing and leaves the posture. Throws InputError unless 0 <= f <= 1.
WalkCycle scale_swing(const WalkCycle& cycle, double f);

// ChangeFeetDistance(d): at every timestep the soles are found by forward kinematics, each is
// moved d/2 mm outward along the torso's Y (left +Y, right -Y) and the legs are solved back by
// inverse kinematics with HipYawPitch held (apply_foot_correction). Throws InputError unless d
// is finite and |d| <= kMaxFeetDistanceChange_mm.
inline constexpr double kMaxFeetDistanceChange_mm = 100.0;  // the feet meet, or the legs run out
WalkCycle change_feet_distance(const NaoKinematics& kinematics, const WalkCycle& cycle,
                               double d_mm);

// SetArms(angle): both arms raised outward in the Y-Z plane by `angle` rad from the cycle's
// baseline (LShoulderRoll += angle, RShoulderRoll -= angle; negative lowers them), each command
// clamped to its joint's limits. Throws InputError unless angle is finite and |angle| <= pi.
WalkCycle set_arms(const WalkCycle& cycle, double angle_rad);

// One piece of advice, with the shared Nao kinematics (nao_kinematics()) or given ones.
// Throws InputError naming the operator and its value when the value is out of range.
WalkCycle apply(const WalkCycle& cycle, const Advice& advice);
WalkCycle apply(const NaoKinematics& kinematics, const WalkCycle& cycle, const Advice& advice);
// Several, in order (each applied to the previous one's result).
WalkCycle apply_all(const WalkCycle& cycle, const std::vector<Advice>& advice);
WalkCycle apply_all(const NaoKinematics& kinematics, const WalkCycle& cycle,
                    const std::vector<Advice>& advice);

// {"operator": "ScaleSwing", "value": 0.8, "unit": ""}; a list is a JSON array of these.
nlohmann::json to_json(const Advice& advice);
nlohmann::json to_json(const std::vector<Advice>& advice);
// Throws InputError naming `where` (a file, a field) and the entry for an unknown operator, a
// missing or non-numeric value or a value out of the operator's range.
Advice advice_from_json(const nlohmann::json& j, const std::string& where);
std::vector<Advice> advice_list_from_json(const nlohmann::json& j, const std::string& where);

// Throws InputError when the value is out of the operator's range.
void check_advice(const Advice& advice);

}  // namespace gaitcoach::controller
