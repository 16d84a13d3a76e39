#pragma once

#include <cstdint>
#include <string>

#include "sim/uncertainty_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The floor is SPL field carpet. Bullet multiplies the two bodies' friction coefficients; the
// robot's links carry 1.0, so `friction` here is the combined coefficient foot-on-carpet.
//
// The carpet's give is stated per square metre of sole (a Winkler foundation: the pressure
// under the sole is proportional to how far it sinks in), not per contact point: Bullet's
// contact stiffness and damping act on each point, so each point is given the share of the sole
// it stands for (the sole's area over the points a sole stands on). Adding points then does not
// stiffen the floor. docs/simulation.md gives the numbers' origin.
struct FloorConfig {
  double friction = 0.8;             // sliding (Coulomb) coefficient, foot on carpet
  double rolling_friction = 0.0;     // boxes do not roll; kept for other shapes
  double spinning_friction = 0.005;  // torsional friction per contact (m)
  // Pressure per metre of sinkage (N/m per m² of sole) and its damping (N·s/m per m²): a
  // standing Nao sinks about 0.26 mm, with a time constant d/k of 6 ms.
  double stiffness_npm_per_m2 = 7.24e6;
  double damping_nspm_per_m2 = 4.34e4;
  // The area each sole presses into the carpet: the Nao's 157 x 88 mm.
  double sole_area_m2 = 0.157 * 0.088;
};

// How a sole touches the floor. Bullet's box-on-plane test reports one point per physics step,
// so a box sole finds two diagonal corners and stands on them (docs/simulation.md).
enum class SoleContact {
  kCorners,     // the sole box on the plane as Bullet does it by default: two corners
  kMultipoint,  // the sole box, with Bullet's perturbed multi-point plane test: four corners
  kBoxFloor,    // the sole box on a floor that is a large box (face against face clipping)
  kPads,        // a pad under each FSR carries the sole; the box above it catches the edges
  // The contact before the soles were mended, for comparisons: corners, the robot's rolling
  // and spinning coefficients 1 (0.8 m of rolling and spinning resistance per contact once
  // Bullet has combined them) and the carpet shared over the two corners it stood on.
  kLegacy,
};

struct SoleConfig {
  SoleContact contact = SoleContact::kPads;
  // kPads: a grid of spheres spanning the FSR rectangle (2 x 2: one under each FSR), their
  // lowest points on the sole plane; the sole box is raised by `edge_clearance_m` so that it
  // meets the carpet only where the foot tilts onto an edge.
  int pad_rows = 2;     // along the foot (x)
  int pad_columns = 2;  // across it (y)
  double pad_radius_m = 0.004;
  double edge_clearance_m = 0.001;
  // The points one sole stands on, over which its carpet area is shared.
  int points_per_sole() const {
    if (contact == SoleContact::kPads) return pad_rows * pad_columns;
    return contact == SoleContact::kLegacy ? 2 : 4;
  }
};

// The names of SoleContact on the command line and in JSON.
const char* sole_contact_name(SoleContact contact);
// Throws InputError naming `where` for an unknown name.
SoleContact parse_sole_contact(const std::string& name, const std::string& where);

// How the servo's damping term meets the physics step (docs/simulation.md, "Stability at 1, 2
// and 5 ms physics steps").
enum class ServoDamping {
  // -kd·q̇ at the step's starting speed, as a digital PD loop at the physics rate computes it.
  // A light link between two servos on parallel axes (the thigh) rings past a 1 ms step.
  kExplicit,
  // -kd·q̇ at the step's end speed of the joint's own link (backward Euler on that link alone):
  // kd / (1 + dt·kd / I_link). The same law as dt -> 0, and never more than I_link / dt, so
  // the thigh stays stable at 2 ms; at 1 ms it damps the fast joints less than kExplicit.
  kImplicit,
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
  ServoDamping damping = ServoDamping::kExplicit;
};

// The names of ServoDamping on the command line and in JSON.
const char* servo_damping_name(ServoDamping damping);
// Throws InputError naming `where` for an unknown name.
ServoDamping parse_servo_damping(const std::string& name, const std::string& where);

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

// Which physics engine moves the simulated Nao (docs/simulation.md: where the two differ).
enum class Physics { kBullet, kMujoco };
const char* physics_name(Physics physics);
// Throws InputError naming `where` for an unknown name.
Physics parse_physics(const std::string& name, const std::string& where);

struct SimConfig {
  Physics physics = Physics::kBullet;
  double physics_dt_s = 0.001;
  double control_dt_s = 0.020;  // ALMotion; 0.010 (DCM) and 0.012 (LoLA) also work
  int solver_iterations = 10;
  FloorConfig floor;
  SoleConfig sole;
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

}  // namespace gaitcoach::sim
