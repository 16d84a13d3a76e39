#include "sim/engine_neutral.hpp"

#include <algorithm>
#include <cmath>

#include "robot/error.hpp"
#include "sim/floor.hpp"
#include "sim/random_streams.hpp"
#include "sim/torso_attitude.hpp"
#include "sim/uncertainty.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

constexpr double kFsrSaturationKg = 25.0 / kGravity;  // 0..25 N each

}  // namespace

EngineNeutralNao::EngineNeutralNao(const SimConfig& cfg)
    : config(cfg), noise_rng(source_stream(cfg.seed, "sensor_noise")) {
  if (!(config.physics_dt_s > 0) || !(config.control_dt_s >= config.physics_dt_s)) {
    throw InputError("simulation: need 0 < physics_dt_s <= control_dt_s");
  }
  const double ratio = config.control_dt_s / config.physics_dt_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw InputError("simulation: the control period must be a whole number of physics steps");
  }
  validate_uncertainty(config.uncertainty, "simulation");
  const UncertaintyConfig& u = config.uncertainty;
  noise_factor = config.noise.enabled ? u.factor(u.sensor_noise) : 0.0;
  auto servo_rng = source_stream(config.seed, "servo");
  servo_error = draw_servo_error(u.servo, u.factor(u.servo), servo_rng);
  // The per-trial bias: drawn once, from its own stream, whether or not the noise is on.
  auto bias_rng = source_stream(config.seed, "sensor_bias");
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (std::size_t k = 0; k < 3; ++k) {
    accel_bias[k] = noise_factor * config.noise.accelerometer_bias_sigma_mps2 * gauss(bias_rng);
    gyro_bias[k] = noise_factor * config.noise.gyroscope_bias_sigma_radps * gauss(bias_rng);
  }
  for (double& b : angle_bias)
    b = noise_factor * config.noise.angle_bias_sigma_rad * gauss(bias_rng);
  if (u.factor(u.pushes) > 0 && u.pushes.force_n > 0) {
    pushes = std::make_unique<PushSchedule>(u.pushes, u.factor(u.pushes),
                                            source_stream(config.seed, "pushes"));
  }
}

int EngineNeutralNao::substeps() const {
  return static_cast<int>(std::lround(config.control_dt_s / config.physics_dt_s));
}

void EngineNeutralNao::queue(const JointCommand& command) {
  JointCommand c = command;
  c.position_rad[RHipYawPitch] = c.position_rad[LHipYawPitch];
  c.stiffness[RHipYawPitch] = c.stiffness[LHipYawPitch];
  last_written = c;
  pending.push_back(c);
}

void EngineNeutralNao::begin_cycle() {
  const int latency = std::max(0, config.servo.latency_cycles);
  while (static_cast<int>(pending.size()) > latency) {
    active = pending.front();
    pending.erase(pending.begin());
  }
  fsr_accumulated_n.fill(0.0);
  fsr_samples = 0;
  contact_force_sum_n = {0.0, 0.0};
  contact_moment_sum = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
}

void EngineNeutralNao::begin_step_contacts() {
  foot_contact = {false, false};
  contact_points = {0, 0};
}

void EngineNeutralNao::add_contact(std::size_t foot, double force_n, const Eigen::Vector3d& p_world,
                                   const Eigen::Vector3d& p_ankle) {
  foot_contact[foot] = true;
  ++contact_points[foot];
  contact_force_sum_n[foot] += force_n;
  contact_moment_sum[foot] += force_n * Eigen::Vector2d(p_world.x(), p_world.y());
  const auto& rect = feet[foot].fsr_rect;
  const double u = std::clamp((p_ankle.x() - rect[0]) / (rect[1] - rect[0]), 0.0, 1.0);
  const double v = std::clamp((p_ankle.y() - rect[2]) / (rect[3] - rect[2]), 0.0, 1.0);
  const std::size_t o = 4 * foot;
  fsr_accumulated_n[o + LFsrFL] += force_n * u * v;
  fsr_accumulated_n[o + LFsrFR] += force_n * u * (1 - v);
  fsr_accumulated_n[o + LFsrRL] += force_n * (1 - u) * v;
  fsr_accumulated_n[o + LFsrRR] += force_n * (1 - u) * (1 - v);
}

SensorFrame EngineNeutralNao::sense(const JointArray<double>& joint_rad,
                                    const Eigen::Isometry3d& torso_world,
                                    const Eigen::Vector3d& omega_world,
                                    const Eigen::Vector3d& imu_velocity_world) {
  SensorFrame f;
  f.time_s = time_s;
  const unsigned bits = static_cast<unsigned>(std::clamp(config.noise.encoder_bits, 1, 30));
  const double quantum = 2.0 * M_PI / static_cast<double>(1u << bits);
  for (const auto& info : joint_table()) {
    const double q = joint_rad[info.joint] + servo_error.encoder_offset_rad[info.joint];
    f.joint_position_rad[info.joint] = noise_factor > 0 ? std::round(q / quantum) * quantum : q;
  }
  const Eigen::Matrix3d r = torso_world.linear();
  Eigen::Vector3d specific_force = Eigen::Vector3d(0, 0, kGravity);
  if (started) {
    specific_force += (imu_velocity_world - previous_imu_velocity) / config.control_dt_s;
  }
  previous_imu_velocity = imu_velocity_world;
  const Eigen::Vector3d acc = r.transpose() * specific_force;
  const Eigen::Vector3d gyro = r.transpose() * omega_world;
  const auto& n = config.noise;
  for (int k = 0; k < 3; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    f.accelerometer_mps2[kk] = acc[k] + accel_bias[kk] + noise(n.accelerometer_sigma_mps2);
    f.gyroscope_radps[kk] = gyro[k] + gyro_bias[kk] + noise(n.gyroscope_sigma_radps);
  }
  f.torso_angle_rad[0] = std::atan2(r(2, 1), r(2, 2)) + angle_bias[0] + noise(n.angle_sigma_rad);
  f.torso_angle_rad[1] =
      std::atan2(-r(2, 0), std::hypot(r(2, 1), r(2, 2))) + angle_bias[1] + noise(n.angle_sigma_rad);
  for (std::size_t k = 0; k < kFsrCount; ++k) {
    const double mean_n = fsr_samples > 0 ? fsr_accumulated_n[k] / fsr_samples : 0.0;
    f.fsr_kg[k] = std::clamp(mean_n / kGravity + noise(n.fsr_sigma_kg), 0.0, kFsrSaturationKg);
  }
  f.battery_charge = 1.0;
  return f;
}

JointArray<double> EngineNeutralNao::rest_at(const JointArray<double>& posture_rad) {
  JointArray<double> q{};
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    q[j] = std::clamp(j == RHipYawPitch ? posture_rad[LHipYawPitch] : posture_rad[j],
                      info.lower_rad, info.upper_rad);
    active.position_rad[j] = q[j];
    active.stiffness[j] = 1.0;
    drive[j] = DriveState{q[j], 0.0, 0};
  }
  last_written = active;
  pending.clear();
  previous_imu_velocity.setZero();
  started = false;
  return q;
}

double EngineNeutralNao::lift_onto(const Floor& floor, const Eigen::Vector3d& torso_world_m,
                                   const std::array<Eigen::Vector3d, 2>& sole_world_m) {
  double lift_m = -1e9;
  for (const Eigen::Vector3d& sole : sole_world_m) {
    const double x = sole.x() - torso_world_m.x();
    const double y = sole.y() - torso_world_m.y();
    // The Nao's sole spans x −0.047..0.11 m and |y| < 0.05 m about the ankle: a margin around it.
    const double floor_m = floor.highest_m(x - 0.06, x + 0.12, y - 0.06, y + 0.06);
    lift_m = std::max(lift_m, floor_m - sole.z());
  }
  return lift_m;
}

std::array<FootContact, 2> EngineNeutralNao::foot_contacts() const {
  const int n = substeps();
  std::array<FootContact, 2> out;
  for (std::size_t f = 0; f < 2; ++f) {
    out[f].points = contact_points[f];
    out[f].force_n = contact_force_sum_n[f] / n;
    if (contact_force_sum_n[f] > 0) {
      out[f].cop_world_m = contact_moment_sum[f] / contact_force_sum_n[f];
    }
  }
  return out;
}

std::array<Eigen::Vector3d, kFsrCount> EngineNeutralNao::fsr_world_m(
    const std::array<Eigen::Isometry3d, 2>& foot_body_world) const {
  std::array<Eigen::Vector3d, kFsrCount> out;
  for (std::size_t f = 0; f < 2; ++f) {
    const Eigen::Isometry3d ankle = foot_body_world[f] * feet[f].ankle_in_body;
    for (std::size_t k = 0; k < 4; ++k) out[4 * f + k] = ankle * feet[f].fsr_in_ankle[k];
  }
  return out;
}

std::array<Eigen::Isometry3d, 2> EngineNeutralNao::sole_poses_world(
    const std::array<Eigen::Isometry3d, 2>& foot_body_world) const {
  return {foot_body_world[0] * feet[0].sole_in_body, foot_body_world[1] * feet[1].sole_in_body};
}

GroundTruth EngineNeutralNao::ground_truth(const Eigen::Isometry3d& torso_world,
                                           const std::array<Eigen::Isometry3d, 2>& foot_body_world,
                                           const JointArray<double>& joint_rad) const {
  GroundTruth g;
  g.time_s = time_s;
  g.torso_position_m = torso_world.translation();
  g.torso_orientation = Eigen::Quaterniond(torso_world.linear());
  const auto soles = sole_poses_world(foot_body_world);
  g.left_sole_m = soles[0].translation();
  g.right_sole_m = soles[1].translation();
  g.left_contact = foot_contact[0];
  g.right_contact = foot_contact[1];
  set_torso_attitude(g, torso_world, config.fall_tilt_rad, config.fall_height_m);
  for (const auto& info : joint_table()) g.joint_position_rad[info.joint] = joint_rad[info.joint];
  return g;
}

}  // namespace gaitcoach::sim
