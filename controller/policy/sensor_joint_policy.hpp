#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/playback/playback.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"

namespace gaitcoach::controller {

// The AAMAS paper's learned policy: single-sensor joint corrections. Each coupled joint's
// correction is a function of one sensor reading; for each of the 256 values the V3 Nao's
// accelerometer could report, a normal distribution is fitted to the corrections the teacher
// gave at that value, and its mean is the correction (AAMAS Algorithm 1:
// NextAction_j = Cycle_j^t + C_j, C_j computed every correction_interval timesteps, 0 between).

// The V3 Nao reported each accelerometer axis as an 8-bit integer over about +-2 g. Its exact
// scale is not published; here +-2 g is cut into 256 equal levels of 4 g / 256 (0.153 m/s^2):
// level = floor((a + 2 g) / (4 g / 256)), readings beyond the range saturating at 0 or 255.
inline constexpr int kAccelerometerLevels = 256;
inline constexpr double kStandardGravity_mps2 = 9.80665;
inline constexpr double kAccelerometerRange_mps2 = 2.0 * kStandardGravity_mps2;
int quantize_accelerometer(double acc_mps2);  // 0..255; NaN gives the middle level, 128
double accelerometer_level_mps2(int level);   // the middle of a level

// A normal distribution fitted by maximum likelihood (sigma with n in the denominator).
struct NormalFit {
  std::size_t count = 0;
  double mean = 0.0;
  double sigma = 0.0;
};

// One joint group driven by one sensor: the hip rolls by AccY, the hip pitches by AccX. The same
// correction goes to the left and the right joint (the teacher's offsets were given that way).
struct SensorJointCoupling {
  std::string name;  // "hip_roll", "hip_pitch"
  SensorChannel sensor = kAccY;
  std::vector<Joint> joints;
  std::array<NormalFit, kAccelerometerLevels> levels{};
  // The fitted mean at the reading's level; 0 at a level the teacher never corrected at.
  double correction_rad(double reading_mps2) const;
};

struct SensorJointModel {
  SensorJointCoupling hip_roll;   // LHipRoll, RHipRoll <- AccY
  SensorJointCoupling hip_pitch;  // LHipPitch, RHipPitch <- AccX
  std::size_t points = 0;
};

// What the sensor-joint model is fitted on: a correction per joint group (hip roll and hip pitch,
// the same offset on both legs) with the smoothed accelerometer at t.
struct SensorJointExample {
  int t = 0;
  double acc_x = 0.0;  // smoothed AccX, m/s^2
  double acc_y = 0.0;  // smoothed AccY, m/s^2
  double hip_roll_correction_rad = 0.0;
  double hip_pitch_correction_rad = 0.0;
};

// A demonstration through the AAMAS paper's interface as the sensor-joint model takes it: each
// joint group's offset averaged over the two legs.
SensorJointExample sensor_joint_example(const HipDemonstration& d);

// The RoboCup paper's bridge from foot displacements to joint corrections ("a simplified inverse
// kinematics calculation"): the demonstration's C applied to wc(t) through FK/IK
// (apply_foot_correction), and the resulting change of the hip roll and hip pitch joints,
// averaged over the two legs, taken as the joint corrections. So the same teacher data can
// train both the LWR policy and the sensor-joint one. Throws InputError for t outside the cycle.
SensorJointExample sensor_joint_example_from_feet(const NaoKinematics& kinematics,
                                                  const WalkCycle& cycle, const Demonstration& d);
std::vector<SensorJointExample> sensor_joint_examples_from_feet(const NaoKinematics& kinematics,
                                                                const WalkCycle& cycle,
                                                                const DemonstrationSet& set);

// An empty model with the two couplings set up (every level zero).
SensorJointModel empty_sensor_joint_model();
// Throws InputError for a non-finite value in a demonstration.
SensorJointModel fit_sensor_joint_model(const std::vector<SensorJointExample>& demonstrations);

// {"policy": "sensor-joint", "quantisation": ..., "couplings": [{"name", "sensor", "joints",
// "levels": [{"level", "count", "mean_rad", "sigma_rad"}, ...only levels with data]}]}
nlohmann::json to_json(const SensorJointModel& model);
SensorJointModel sensor_joint_model_from_json(const nlohmann::json& j, const std::string& where);
void save_sensor_joint_model(const std::filesystem::path& path, const SensorJointModel& model);
SensorJointModel load_sensor_joint_model(const std::filesystem::path& path);

struct SensorJointOptions {
  int correction_interval = 1;  // timesteps of the cycle; 1: every timestep
  int smoothing_window = SensorSmoother::kDefaultWindow;
  bool correction_start = false;  // as ClosedLoopOptions
  CyclePlayer::Options player;
};

// Corrected commands are clamped to the joints' limits.
class SensorJointPolicy : public WalkPolicy {
 public:
  // Throws InputError for an empty cycle or options out of range.
  SensorJointPolicy(WalkCycle cycle, SensorJointModel model, SensorJointOptions options = {},
                    std::string name = "sensor-joint");
  std::string name() const override { return name_; }
  std::unique_ptr<CycleController> start(double cycle_s) const override;
  nlohmann::json describe() const override;
  const SensorJointModel& model() const { return model_; }

 private:
  WalkCycle cycle_;
  SensorJointModel model_;
  SensorJointOptions options_;
  std::string name_;
};

// The AAMAS paper's hand-tuned closed loop: "couples the roll and pitch angles of torso ... to
// roll and pitch corrections on both left and right sides using a linear function C = A X + B":
// X the smoothed AngleX (roll) for both hip rolls, AngleY (pitch) for both hip pitches. A and B
// are chosen by `gaitcoach tune` on the tuning seeds (docs/deviations.md, "The hand-tuned loop").
struct LinearCorrection {
  double a = 0.0;      // rad of correction per rad of torso angle
  double b_rad = 0.0;  // rad
  double operator()(double x_rad) const { return a * x_rad + b_rad; }
};

// With positive A a torso leaning forward (AngleY > 0) or to its right (AngleX > 0) is pushed
// back upright: raising a hip or ankle pitch (roll) with the foot planted turns the torso back
// about Y (X). The default A values are starting values, not tuned ones. B = 0 by default;
// centred_on() sets it so that C = 0 at the stable walk's mean torso angles.
// eight_joints, not the paper's: both ankles' roll and pitch corrected too (A 0.1 and 0.15, the
// ZMP engine's own torso-angle feedback for the ankle pitch), the loop before issue 19.
struct HandTunedGains {
  LinearCorrection hip_roll{0.1, 0.0};      // X = AngleX
  LinearCorrection ankle_roll{0.1, 0.0};    // X = AngleX, eight_joints only
  LinearCorrection hip_pitch{0.1, 0.0};     // X = AngleY
  LinearCorrection ankle_pitch{0.15, 0.0};  // X = AngleY, eight_joints only
  bool eight_joints = false;
};
// B = -A * (mean over t of mu_AngleX(t) or mu_AngleY(t)). Throws InputError for an empty model.
HandTunedGains centred_on(HandTunedGains gains, const SensorModel& model);

struct HandTunedOptions {
  int smoothing_window = SensorSmoother::kDefaultWindow;
  bool correction_start = false;  // as ClosedLoopOptions
  CyclePlayer::Options player;
};

// The joint corrections of the hand-tuned loop for smoothed torso angles {AngleX, AngleY} (rad):
// every joint 0 except the four hips it drives (eight with the ankles).
JointArray<double> hand_tuned_corrections(const HandTunedGains& gains,
                                          const std::array<double, 2>& torso_angle_rad);

class HandTunedPolicy : public WalkPolicy {
 public:
  // Throws InputError for an empty cycle, a non-finite gain or options out of range.
  HandTunedPolicy(WalkCycle cycle, HandTunedGains gains = {}, HandTunedOptions options = {},
                  std::string name = "hand-tuned");
  std::string name() const override { return name_; }
  std::unique_ptr<CycleController> start(double cycle_s) const override;
  nlohmann::json describe() const override;
  const HandTunedGains& gains() const { return gains_; }

 private:
  WalkCycle cycle_;
  HandTunedGains gains_;
  HandTunedOptions options_;
  std::string name_;
};

}  // namespace gaitcoach::controller
