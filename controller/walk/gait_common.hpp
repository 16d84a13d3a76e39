#pragma once

#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "controller/uses.hpp"
#include "robot/joints.hpp"
#include "robot/kinematics.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// Where the soles should be, relative to the torso origin, in a frame that has the torso's
// heading but is level with the floor (x forward, y left, z up).
struct FeetTarget {
  Eigen::Vector3d left_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_m = Eigen::Vector3d::Zero();
};

// Legs by inverse kinematics (HipYawPitch held at 0, the papers' straight walk), the torso
// pitched forward by torso_pitch_rad and rolled by torso_roll_rad over level soles.
// Writes the twelve leg joints of `joints`.
void legs_from_feet(const NaoKinematics& kinematics, const FeetTarget& feet, double torso_pitch_rad,
                    double torso_roll_rad, JointArray<double>& joints);

// The walk engines' arm posture: arms at the sides, swung in pitch by `swing_rad` (left arm
// forward for positive values, right arm back).
void arms_posture(double swing_rad, JointArray<double>& joints);

// Leads the knee commands against their servos' lag: each knee's command gets its rate of
// change over the last control cycle times `lead_s` added to it. The servos hold a knee tens of
// milliseconds behind its command, most of all the swing knee straightening before its foot
// lands; without a lead that foot lands late and on its toe (docs/walk-engines.md).
class KneeLead {
 public:
  KneeLead(double lead_s, double cycle_s) : lead_s_(lead_s), cycle_s_(cycle_s) {}
  // `q` holds the engine's planned command; `active` false (while blending from standing) only
  // remembers it.
  void apply(JointArray<double>& q, bool active);

 private:
  double lead_s_;
  double cycle_s_;
  bool has_last_ = false;
  std::array<double, 2> last_{};
};

// gaitcoach's own Nao, for the engines' kinematics.
const NaoKinematics& nao_kinematics();

// Blends from the measured posture into the engine's first posture during the first
// `duration_s` of walking, so that every engine starts from wherever the robot stands.
class StartBlend {
 public:
  explicit StartBlend(double duration_s) : duration_s_(duration_s) {}
  // Returns the blended command positions; captures the start posture on the first call.
  JointArray<double> apply(const SensorFrame& frame, const JointArray<double>& target, double t_s);
  bool done(double t_s) const { return t_s >= duration_s_; }
  double duration_s() const { return duration_s_; }

 private:
  double duration_s_;
  bool captured_ = false;
  JointArray<double> start_{};
};

double smoothstep(double x);  // 0 for x <= 0, 1 for x >= 1, C1-smooth between

// Reads a parameter override: `overrides[name]` if present (must be a number), else `value`.
// Throws InputError for a non-number. `known` collects names, so that unknown ones are refused.
double param(const nlohmann::json& overrides, const std::string& name, double value,
             std::vector<std::string>& known);
void refuse_unknown(const nlohmann::json& overrides, const std::vector<std::string>& known,
                    const std::string& engine);

}  // namespace gaitcoach::controller
