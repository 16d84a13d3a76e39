#include "controller/policy/sensor_joint_policy.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

constexpr double kLevelWidth_mps2 = 2.0 * kAccelerometerRange_mps2 / kAccelerometerLevels;

SensorJointCoupling coupling(std::string name, SensorChannel sensor, std::vector<Joint> joints) {
  SensorJointCoupling c;
  c.name = std::move(name);
  c.sensor = sensor;
  c.joints = std::move(joints);
  return c;
}

void fit_levels(SensorJointCoupling& c, const std::vector<std::vector<double>>& values) {
  for (int level = 0; level < kAccelerometerLevels; ++level) {
    const auto& v = values[static_cast<std::size_t>(level)];
    NormalFit& fit = c.levels[static_cast<std::size_t>(level)];
    fit = {};
    if (v.empty()) continue;
    fit.count = v.size();
    double sum = 0.0;
    for (double x : v) sum += x;
    fit.mean = sum / static_cast<double>(v.size());
    double ss = 0.0;
    for (double x : v) ss += (x - fit.mean) * (x - fit.mean);
    fit.sigma = std::sqrt(ss / static_cast<double>(v.size()));
  }
}

class SensorJointController : public CycleController {
 public:
  SensorJointController(const WalkCycle& cycle, const SensorJointModel& model,
                        const SensorJointOptions& options, double cycle_s)
      : player_(cycle, cycle_s, options.player),
        model_(model),
        options_(options),
        smoother_(options.smoothing_window),
        start_(options.smoothing_window, !options.correction_start) {}

  // AAMAS Algorithm 1, one pass of its loop.
  JointCommand step(const SensorFrame& frame) override {
    // S_t <- readSensors(); smoothSensors(S_t)
    const auto& S = smoother_.add(sensor_channels(frame));
    // Cycle_j^timestep
    JointArray<double> next_action = player_.next(frame);
    const int timestep = player_.position();
    if (!start_.update(player_)) return full_stiffness(next_action);
    // C_j = calculateCorrection(S_t, j) every correction_interval timesteps, 0 otherwise;
    // NextAction_j <- Cycle_j^timestep + C_j
    if (timestep % options_.correction_interval == 0) {
      bool corrected = false;
      for (const SensorJointCoupling* c : {&model_.hip_roll, &model_.hip_pitch}) {
        const double C = c->correction_rad(S[static_cast<std::size_t>(c->sensor)]);
        for (Joint j : c->joints) next_action[j] += C;
        corrected = corrected || C != 0.0;
      }
      next_action = clamp_to_limits(next_action);
      if (corrected) ++corrected_cycles_;
    }
    return full_stiffness(next_action);
  }
  int cycle_position() const override { return player_.position(); }
  std::optional<long> corrected_cycles() const override { return corrected_cycles_; }

 private:
  CyclePlayer player_;
  const SensorJointModel& model_;
  SensorJointOptions options_;
  SensorSmoother smoother_;
  CorrectionStart start_;
  long corrected_cycles_ = 0;
};

class HandTunedController : public CycleController {
 public:
  HandTunedController(const WalkCycle& cycle, const HandTunedGains& gains,
                      const HandTunedOptions& options, double cycle_s)
      : player_(cycle, cycle_s, options.player),
        gains_(gains),
        options_(options),
        smoother_(options.smoothing_window),
        start_(options.smoothing_window, !options.correction_start) {}

  JointCommand step(const SensorFrame& frame) override {
    const auto& S = smoother_.add(sensor_channels(frame));
    JointArray<double> q = player_.next(frame);
    if (!start_.update(player_)) return full_stiffness(q);
    const JointArray<double> C = hand_tuned_corrections(gains_, {S[kAngleX], S[kAngleY]});
    bool corrected = false;
    for (std::size_t j = 0; j < q.size(); ++j) {
      q[j] += C[j];
      corrected = corrected || C[j] != 0.0;
    }
    if (corrected) ++corrected_cycles_;
    return full_stiffness(clamp_to_limits(q));
  }
  int cycle_position() const override { return player_.position(); }
  std::optional<long> corrected_cycles() const override { return corrected_cycles_; }

 private:
  CyclePlayer player_;
  const HandTunedGains& gains_;
  HandTunedOptions options_;
  SensorSmoother smoother_;
  CorrectionStart start_;
  long corrected_cycles_ = 0;
};

nlohmann::json linear_json(const LinearCorrection& c) {
  return {{"a", c.a}, {"b_rad", c.b_rad}};
}

}  // namespace

int quantize_accelerometer(double acc_mps2) {
  if (std::isnan(acc_mps2)) return kAccelerometerLevels / 2;
  const double level = std::floor((acc_mps2 + kAccelerometerRange_mps2) / kLevelWidth_mps2);
  return static_cast<int>(std::clamp(level, 0.0, kAccelerometerLevels - 1.0));
}

double accelerometer_level_mps2(int level) {
  return -kAccelerometerRange_mps2 + (level + 0.5) * kLevelWidth_mps2;
}

double SensorJointCoupling::correction_rad(double reading_mps2) const {
  return levels[static_cast<std::size_t>(quantize_accelerometer(reading_mps2))].mean;
}

SensorJointExample sensor_joint_example(const HipDemonstration& d) {
  const HipCorrection& c = d.correction;
  return {d.t, d.sensors[0], d.sensors[1], 0.5 * (c.left_roll_rad + c.right_roll_rad),
          0.5 * (c.left_pitch_rad + c.right_pitch_rad)};
}

SensorJointExample sensor_joint_example_from_feet(const NaoKinematics& kinematics,
                                                  const WalkCycle& cycle, const Demonstration& d) {
  if (d.t < 0 || d.t >= cycle.T()) {
    throw InputError("joint demonstration: t = " + std::to_string(d.t) +
                     " is outside the walk cycle [0, " + std::to_string(cycle.T()) + ")");
  }
  const JointArray<double>& wc = cycle.at(d.t);
  const JointArray<double> q = apply_foot_correction(kinematics, wc, d.correction);
  SensorJointExample j;
  j.t = d.t;
  j.acc_x = d.sensors[0];
  j.acc_y = d.sensors[1];
  j.hip_roll_correction_rad = 0.5 * ((q[LHipRoll] - wc[LHipRoll]) + (q[RHipRoll] - wc[RHipRoll]));
  j.hip_pitch_correction_rad =
      0.5 * ((q[LHipPitch] - wc[LHipPitch]) + (q[RHipPitch] - wc[RHipPitch]));
  return j;
}

std::vector<SensorJointExample> sensor_joint_examples_from_feet(const NaoKinematics& kinematics,
                                                                const WalkCycle& cycle,
                                                                const DemonstrationSet& set) {
  std::vector<SensorJointExample> out;
  out.reserve(set.size());
  for (const auto& d : set.points)
    out.push_back(sensor_joint_example_from_feet(kinematics, cycle, d));
  return out;
}

SensorJointModel empty_sensor_joint_model() {
  SensorJointModel m;
  m.hip_roll = coupling("hip_roll", kAccY, {LHipRoll, RHipRoll});
  m.hip_pitch = coupling("hip_pitch", kAccX, {LHipPitch, RHipPitch});
  return m;
}

SensorJointModel fit_sensor_joint_model(const std::vector<SensorJointExample>& demonstrations) {
  SensorJointModel m = empty_sensor_joint_model();
  std::vector<std::vector<double>> roll(kAccelerometerLevels), pitch(kAccelerometerLevels);
  for (std::size_t i = 0; i < demonstrations.size(); ++i) {
    const auto& d = demonstrations[i];
    if (!std::isfinite(d.acc_x) || !std::isfinite(d.acc_y) ||
        !std::isfinite(d.hip_roll_correction_rad) || !std::isfinite(d.hip_pitch_correction_rad)) {
      throw InputError("sensor-joint fit: joint demonstration " + std::to_string(i) +
                       " has a non-finite value");
    }
    roll[static_cast<std::size_t>(quantize_accelerometer(d.acc_y))].push_back(
        d.hip_roll_correction_rad);
    pitch[static_cast<std::size_t>(quantize_accelerometer(d.acc_x))].push_back(
        d.hip_pitch_correction_rad);
  }
  fit_levels(m.hip_roll, roll);
  fit_levels(m.hip_pitch, pitch);
  m.points = demonstrations.size();
  return m;
}

nlohmann::json to_json(const SensorJointModel& model) {
  nlohmann::ordered_json j;
  j["policy"] = "sensor-joint";
  j["quantisation"] = {{"levels", kAccelerometerLevels},
                       {"range_mps2", kAccelerometerRange_mps2},
                       {"level_width_mps2", kLevelWidth_mps2}};
  j["points"] = model.points;
  j["couplings"] = nlohmann::ordered_json::array();
  for (const SensorJointCoupling* c : {&model.hip_roll, &model.hip_pitch}) {
    nlohmann::ordered_json cj;
    cj["name"] = c->name;
    cj["sensor"] = sensor_channel_names()[static_cast<std::size_t>(c->sensor)];
    cj["joints"] = nlohmann::json::array();
    for (Joint joint : c->joints) cj["joints"].push_back(std::string(joint_name(joint)));
    cj["levels"] = nlohmann::ordered_json::array();
    for (int level = 0; level < kAccelerometerLevels; ++level) {
      const NormalFit& f = c->levels[static_cast<std::size_t>(level)];
      if (f.count == 0) continue;
      cj["levels"].push_back(
          {{"level", level}, {"count", f.count}, {"mean_rad", f.mean}, {"sigma_rad", f.sigma}});
    }
    j["couplings"].push_back(cj);
  }
  return j;
}

SensorJointModel sensor_joint_model_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || j.value("policy", std::string()) != "sensor-joint" ||
      !j.contains("couplings") || !j["couplings"].is_array() || j["couplings"].size() != 2) {
    throw InputError(where +
                     ": expected {\"policy\": \"sensor-joint\", \"couplings\": [hip_roll, "
                     "hip_pitch]}");
  }
  SensorJointModel m = empty_sensor_joint_model();
  if (j.contains("points") && j["points"].is_number_unsigned()) {
    m.points = j["points"].get<std::size_t>();
  }
  SensorJointCoupling* targets[2] = {&m.hip_roll, &m.hip_pitch};
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& cj = j["couplings"][k];
    const std::string at = where + ": couplings[" + std::to_string(k) + "]";
    if (!cj.is_object() || cj.value("name", std::string()) != targets[k]->name ||
        !cj.contains("levels") || !cj["levels"].is_array()) {
      throw InputError(at + ": expected {\"name\": \"" + targets[k]->name +
                       "\", \"levels\": [...]}");
    }
    for (const auto& lj : cj["levels"]) {
      if (!lj.is_object() || !lj.contains("level") || !lj["level"].is_number_integer() ||
          !lj.contains("count") || !lj["count"].is_number_unsigned() || !lj.contains("mean_rad") ||
          !lj["mean_rad"].is_number() || !lj.contains("sigma_rad") ||
          !lj["sigma_rad"].is_number()) {
        throw InputError(at +
                         ": a level needs integer level and count, numbers mean_rad, sigma_rad");
      }
      const int level = json_whole_number<int>(lj["level"], "level", at);
      if (level < 0 || level >= kAccelerometerLevels) {
        throw InputError(at + ": level " + std::to_string(level) + " is outside 0..255");
      }
      NormalFit& f = targets[k]->levels[static_cast<std::size_t>(level)];
      f.count = lj["count"].get<std::size_t>();
      f.mean = lj["mean_rad"].get<double>();
      f.sigma = lj["sigma_rad"].get<double>();
      // A joint correction within a full turn, its spread too (1e999 parses as infinity).
      constexpr double kFullTurnRad = 6.283185307179586;
      if (!(std::abs(f.mean) <= kFullTurnRad) || !(f.sigma >= 0.0 && f.sigma <= kFullTurnRad)) {
        throw InputError(at + ", level " + std::to_string(level) + ": mean_rad " +
                         lj["mean_rad"].dump() + " and sigma_rad " + lj["sigma_rad"].dump() +
                         " must be within a full turn (sigma_rad >= 0)");
      }
    }
  }
  return m;
}

void save_sensor_joint_model(const std::filesystem::path& path, const SensorJointModel& model) {
  write_file_atomic(path, to_json(model).dump(2) + "\n");
}

SensorJointModel load_sensor_joint_model(const std::filesystem::path& path) {
  return sensor_joint_model_from_json(read_json_file(path), path.string());
}

SensorJointPolicy::SensorJointPolicy(WalkCycle cycle, SensorJointModel model,
                                     SensorJointOptions options, std::string name)
    : cycle_(std::move(cycle)),
      model_(std::move(model)),
      options_(std::move(options)),
      name_(std::move(name)) {
  if (cycle_.T() == 0) throw InputError(name_ + ": the walk cycle is empty");
  if (options_.correction_interval < 1) {
    throw InputError(name_ + ": the correction interval must be at least 1 timestep");
  }
  if (options_.smoothing_window < 1) {
    throw InputError(name_ + ": the smoothing window must be at least 1 control cycle");
  }
}

std::unique_ptr<CycleController> SensorJointPolicy::start(double cycle_s) const {
  return std::make_unique<SensorJointController>(cycle_, model_, options_, cycle_s);
}

nlohmann::json SensorJointPolicy::describe() const {
  nlohmann::ordered_json j;
  j["policy"] = name_;
  j["algorithm"] = "AAMAS Algorithm 1 (single-sensor joint corrections)";
  j["T"] = cycle_.T();
  j["correction_interval"] = options_.correction_interval;
  j["smoothing_window"] = options_.smoothing_window;
  j["points"] = model_.points;
  j["additions"] = {{"correction_start", options_.correction_start}};
  return j;
}

HandTunedGains centred_on(HandTunedGains g, const SensorModel& model) {
  if (model.T() == 0) throw InputError("hand-tuned gains: the sensor model is empty");
  double roll = 0.0, pitch = 0.0;
  for (const auto& mu : model.mean) {
    roll += mu[kAngleX];
    pitch += mu[kAngleY];
  }
  roll /= model.T();
  pitch /= model.T();
  g.hip_roll.b_rad = -g.hip_roll.a * roll;
  g.ankle_roll.b_rad = -g.ankle_roll.a * roll;
  g.hip_pitch.b_rad = -g.hip_pitch.a * pitch;
  g.ankle_pitch.b_rad = -g.ankle_pitch.a * pitch;
  return g;
}

JointArray<double> hand_tuned_corrections(const HandTunedGains& g,
                                          const std::array<double, 2>& torso_angle_rad) {
  JointArray<double> C{};
  const double roll = torso_angle_rad[0];
  const double pitch = torso_angle_rad[1];
  C[LHipRoll] = C[RHipRoll] = g.hip_roll(roll);
  C[LHipPitch] = C[RHipPitch] = g.hip_pitch(pitch);
  if (g.eight_joints) {
    C[LAnkleRoll] = C[RAnkleRoll] = g.ankle_roll(roll);
    C[LAnklePitch] = C[RAnklePitch] = g.ankle_pitch(pitch);
  }
  return C;
}

HandTunedPolicy::HandTunedPolicy(WalkCycle cycle, HandTunedGains gains, HandTunedOptions options,
                                 std::string name)
    : cycle_(std::move(cycle)),
      gains_(gains),
      options_(std::move(options)),
      name_(std::move(name)) {
  if (cycle_.T() == 0) throw InputError(name_ + ": the walk cycle is empty");
  for (const LinearCorrection* c :
       {&gains_.hip_roll, &gains_.ankle_roll, &gains_.hip_pitch, &gains_.ankle_pitch}) {
    if (!std::isfinite(c->a) || !std::isfinite(c->b_rad)) {
      throw InputError(name_ + ": a gain A or offset B is not a finite number");
    }
  }
  if (options_.smoothing_window < 1) {
    throw InputError(name_ + ": the smoothing window must be at least 1 control cycle");
  }
}

std::unique_ptr<CycleController> HandTunedPolicy::start(double cycle_s) const {
  return std::make_unique<HandTunedController>(cycle_, gains_, options_, cycle_s);
}

nlohmann::json HandTunedPolicy::describe() const {
  nlohmann::ordered_json j;
  j["policy"] = name_;
  j["algorithm"] = "AAMAS hand-tuned closed loop, C = A X + B on the torso angles";
  j["T"] = cycle_.T();
  j["joints"] = gains_.eight_joints ? "hips and ankles" : "hips";
  j["hip_roll"] = linear_json(gains_.hip_roll);
  j["hip_pitch"] = linear_json(gains_.hip_pitch);
  if (gains_.eight_joints) {
    j["ankle_roll"] = linear_json(gains_.ankle_roll);
    j["ankle_pitch"] = linear_json(gains_.ankle_pitch);
  }
  j["smoothing_window"] = options_.smoothing_window;
  j["additions"] = {{"correction_start", options_.correction_start},
                    {"eight_joints", gains_.eight_joints}};
  return j;
}

}  // namespace gaitcoach::controller
