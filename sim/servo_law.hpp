#pragma once

#include "robot/joints.hpp"
#include "sim/sim_config.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The Nao's position servo as a law from a joint's state to its torque, free of any physics
// engine: every engine applies the same torque for the same error and speed.

// The motor side of a gear train with play: the motor turns freely across the gap and drives
// the joint only while it presses on one of the gap's faces.
struct DriveState {
  double motor_rad = 0.0;  // the motor's position, in joint units
  double motor_radps = 0.0;
  int side = 0;  // +1 / -1: pressing the joint forward / back; 0: crossing the gap
};

struct ServoParams {
  double kp = 0.0;
  double kd = 0.0;
  double stall_torque_nm = 0.0;
  double no_load_speed_radps = 0.0;
  double friction_nm_per_radps = 0.0;  // gear train viscous loss, present at any stiffness
  double motor_inertia_kgm2 = 0.0;     // the rotor's inertia through the gears (the armature)
  // ServoDamping::kImplicit: the joint's own link about its axis, on which the damping is taken
  // at the step's end speed; 0 for kExplicit.
  double damping_inertia_kgm2 = 0.0;
};

// HipYawPitch, HipRoll and AnkleRoll: the joints geared 201.3 : 1.
bool is_roll_group(Joint j);

// The reflected rotor inertia the servo config gives each joint.
JointArray<double> servo_armature(const ServoConfig& config);

// One joint's servo parameters: `effective_inertia_kgm2` is the subtree's inertia about the
// axis (armature included), from which kd follows; `link_inertia_kgm2` the joint's own link
// alone (armature included), for ServoDamping::kImplicit; `kp_factor` is the trial's servo error.
ServoParams servo_params(Joint j, const ServoConfig& config, double effective_inertia_kgm2,
                         double link_inertia_kgm2, double kp_factor, double armature_kgm2);

// The joint torque for one physics step of `dt_s`. `driven` is false for RHipYawPitch, which
// its partner's motor drives through the coupling: it feels only the gear loss. `drive` is the
// motor side's state, advanced here when the joint has play (`backlash_rad` > 0).
double servo_torque(const ServoParams& p, double target_rad, double stiffness, double q_rad,
                    double qd_radps, double encoder_offset_rad, double backlash_rad,
                    DriveState& drive, double dt_s, bool driven);

}  // namespace gaitcoach::sim
