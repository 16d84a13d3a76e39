#pragma once

#include <cstdint>
#include <string>

#include "sim/uncertainty_config.hpp"

namespace gaitcoach {

// The floor is SPL field carpet. Bullet multiplies the two bodies' friction coefficients; the
// robot's links carry 1.0, so `friction` here is the combined coefficient foot-on-carpet.
struct FloorConfig {
  double friction = 0.8;                 // sliding (Coulomb) coefficient, foot on carpet
  double rolling_friction = 0.0;         // boxes do not roll; kept for other shapes
  double spinning_friction = 0.005;      // torsional friction per contact (m)
  double contact_stiffness_npm = 5.0e4;  // per contact point: the carpet's give
  double contact_damping_nspm = 3.0e2;
};

// Position servos as on the Nao: a PD loop at the physics rate with the torque capped by the
// motor's torque-speed line, scaled by stiffness 0..1 as on NAOqi and LoLA.
struct ServoConfig {
  double leg_kp_nm_per_rad = 100.0;
  double arm_kp_nm_per_rad = 12.0;
  double head_kp_nm_per_rad = 8.0;
  double damping_ratio = 0.8;  // kd follows from kp and each joint's effective inertia
  // Reflected rotor inertia (rotor inertia x gear ratio^2), added to the child link about the
  // joint axis: it is what keeps a geared servo's light links from ringing.
  double leg_armature_kgm2_roll = 3.5e-3;   // ratio 201.3 (HipYawPitch, HipRoll, AnkleRoll)
  double leg_armature_kgm2_pitch = 1.5e-3;  // ratio 130.85 (HipPitch, KneePitch, AnklePitch)
  double arm_armature_kgm2 = 5.0e-4;
  // Torque cap = torque_scale x stall torque at the joint (NAO6 datasheet through the gears).
  double torque_scale = 0.5;
  int latency_cycles = 1;  // a command takes effect one control cycle after it is written
};

// Sensor noise (white noise per sample, a bias drawn once per trial), seeded: source 2 of the
// uncertainty model, switched and scaled by UncertaintyConfig::sensor_noise.
struct SensorNoiseConfig {
  bool enabled = true;
  double accelerometer_sigma_mps2 = 0.0193;  // sqrt(3.74e-4), B-Human's simulator
  double accelerometer_bias_sigma_mps2 = 0.05;
  double gyroscope_sigma_radps = 0.00197;  // sqrt(3.87e-6)
  double gyroscope_bias_sigma_radps = 0.002;
  double angle_sigma_rad = 0.002;
  double angle_bias_sigma_rad = 0.002;  // the inertial unit's filtered angle is off by a little
  double fsr_sigma_kg = 0.01;
  int encoder_bits = 12;
};

struct SimConfig {
  double physics_dt_s = 0.001;
  double control_dt_s = 0.020;  // ALMotion; 0.010 (DCM) and 0.012 (LoLA) also work
  int solver_iterations = 10;
  FloorConfig floor;
  ServoConfig servo;
  SensorNoiseConfig noise;
  // Off except the sensor noise unless chosen (the command line's --uncertainty defaults to
  // UncertaintyConfig::defaults()).
  UncertaintyConfig uncertainty = UncertaintyConfig::sensors_only();
  // Fall: torso tilt over this angle, or torso origin below this height.
  double fall_tilt_rad = 50.0 * 3.14159265358979323846 / 180.0;
  double fall_height_m = 0.18;
  std::uint64_t seed = 1;
};

}  // namespace gaitcoach
