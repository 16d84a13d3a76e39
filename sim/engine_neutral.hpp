#pragma once

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <memory>
#include <random>
#include <vector>

#include "robot/joints.hpp"
#include "robot/robot_interface.hpp"
#include "sim/articulation.hpp"
#include "sim/push_schedule.hpp"
#include "sim/servo_error.hpp"
#include "sim/servo_law.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulated_robot.hpp"
#include "sim/sole_geometry.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

class Floor;

// Standard gravity, m/s^2: both engines' worlds and the accelerometer and foot sensors.
inline constexpr double kGravity = 9.81;

// What a simulated Nao is apart from its physics engine, held once for both engines' robots
// (SimRobot on Bullet, MujocoRobot on MuJoCo), so that the two differ only in their physics: the
// trial's draws of the uncertainty model, the command queue with its latency, the floor's load on
// the feet over a control cycle, and the sensor model that turns the engine's state into a
// SensorFrame. Each engine's Impl derives from it and adds its world.
struct EngineNeutralNao {
  // Checks the time steps and draws the trial's servo error, sensor biases and pushes from
  // config.seed's streams. Throws InputError for steps that do not fit.
  explicit EngineNeutralNao(const SimConfig& cfg);

  SimConfig config;

  // This trial's draws of the uncertainty model.
  ServoError servo_error;
  std::unique_ptr<PushSchedule> pushes;
  double noise_factor = 0.0;  // sensor noise sigmas x this (0: noise off)

  // The servos and the commands they follow: `pending` waits config.servo.latency_cycles control
  // cycles before it becomes `active`.
  JointArray<ServoParams> servo{};
  JointArray<DriveState> drive{};
  JointArray<double> last_torque{};  // what the servo law gave each joint at the last step
  JointCommand active{};
  std::vector<JointCommand> pending;
  JointCommand last_written{};

  // Sensors.
  std::mt19937_64 noise_rng;
  std::array<double, 3> accel_bias{};
  std::array<double, 3> gyro_bias{};
  std::array<double, 2> angle_bias{};
  Eigen::Vector3d imu_in_torso{-0.008, 0.00606, 0.027};
  Eigen::Vector3d previous_imu_velocity = Eigen::Vector3d::Zero();

  // The feet (left, right) and the floor's load on them. Per foot over the last control cycle:
  // each FSR's share of the contact force summed over the physics steps, the force summed and its
  // moment about the world origin's vertical (for the centre of pressure); and whether it touched
  // and with how many points at the last physics step.
  std::array<FootGeometry, 2> feet;
  std::array<double, kFsrCount> fsr_accumulated_n{};
  int fsr_samples = 0;
  std::array<bool, 2> foot_contact{};
  std::array<double, 2> contact_force_sum_n{};
  std::array<Eigen::Vector2d, 2> contact_moment_sum{};
  std::array<int, 2> contact_points{};

  int torso_body = 0;
  Eigen::Isometry3d torso_in_body = Eigen::Isometry3d::Identity();
  double time_s = 0.0;
  long steps = 0;
  // Wall time spent inside the engine's own step (stepSimulation, mj_step), for the benchmarks.
  std::chrono::nanoseconds engine_step_time{0};
  bool started = false;
  double total_mass = 0.0;

  int substeps() const;  // physics steps per control cycle

  // write(): the command queued, with RHipYawPitch following LHipYawPitch (one motor).
  void queue(const JointCommand& command);
  // At the start of a control cycle: the command whose latency has passed becomes active, and
  // the cycle's load sums start from zero.
  void begin_cycle();
  // Before each physics step's contacts are read.
  void begin_step_contacts();
  // One contact point of the floor on foot `foot` pressing with force_n (> 0) at p_world, which
  // is p_ankle in that foot's ankle frame: shared over the four FSRs bilinearly by where it lies
  // in the FSR rectangle (clamped to it).
  void add_contact(std::size_t foot, double force_n, const Eigen::Vector3d& p_world,
                   const Eigen::Vector3d& p_ankle);
  void end_step_contacts() { ++fsr_samples; }

  // The IMU's point in the world, for the engine to give its velocity to sense().
  Eigen::Vector3d imu_world(const Eigen::Isometry3d& torso_world) const {
    return torso_world * imu_in_torso;
  }
  // The sensor frame of the current state: true joint angles (the encoders add their offsets and
  // quantisation), the torso's pose, its angular velocity and the IMU point's velocity in the
  // world, and the FSR load of the last cycle; with this trial's noise and biases.
  SensorFrame sense(const JointArray<double>& joint_rad, const Eigen::Isometry3d& torso_world,
                    const Eigen::Vector3d& omega_world, const Eigen::Vector3d& imu_velocity_world);

  // reset_posture()'s part that is not the engine's: the posture clamped to the joint limits
  // (RHipYawPitch as LHipYawPitch), made the active and last written command at full
  // stiffness with the servos at rest there, the queue emptied. Returns the clamped angles.
  JointArray<double> rest_at(const JointArray<double>& posture_rad);
  // How far to raise a robot whose torso is above torso_world_m and whose soles are at
  // sole_world_m, once moved so that the torso is above the origin, for the sole with the
  // least room to touch the floor (on an uneven floor: its highest point under that sole).
  static double lift_onto(const Floor& floor, const Eigen::Vector3d& torso_world_m,
                          const std::array<Eigen::Vector3d, 2>& sole_world_m);

  std::array<FootContact, 2> foot_contacts() const;
  // From each foot's body pose in the world.
  std::array<Eigen::Vector3d, kFsrCount> fsr_world_m(
      const std::array<Eigen::Isometry3d, 2>& foot_body_world) const;
  std::array<Eigen::Isometry3d, 2> sole_poses_world(
      const std::array<Eigen::Isometry3d, 2>& foot_body_world) const;
  // The ground truth's parts both engines fill alike: time, torso pose and attitude, soles,
  // contacts and joint angles. The engine adds the torso's velocities.
  GroundTruth ground_truth(const Eigen::Isometry3d& torso_world,
                           const std::array<Eigen::Isometry3d, 2>& foot_body_world,
                           const JointArray<double>& joint_rad) const;

  double noise(double sigma) {
    if (noise_factor <= 0 || sigma <= 0) return 0.0;
    return std::normal_distribution<double>(0.0, noise_factor * sigma)(noise_rng);
  }
};

// Every link's pose in the world, from each articulation body's pose (body_world(b)).
template <typename BodyWorld>
std::vector<BodyPose> link_poses(const Articulation& art, const BodyWorld& body_world) {
  std::vector<BodyPose> out;
  for (std::size_t b = 0; b < art.bodies.size(); ++b) {
    const Eigen::Isometry3d world = body_world(static_cast<int>(b));
    for (const auto& [name, pose] : art.bodies[b].links) out.push_back({name, world * pose});
  }
  return out;
}

}  // namespace gaitcoach::sim
