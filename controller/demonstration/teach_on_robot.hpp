#pragma once

#include <functional>
#include <vector>

#include "controller/demonstration/demonstration_session.hpp"
#include "controller/runtime/run_loop.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"
#include "robot/robot_interface.hpp"

namespace gaitcoach::controller {

// Phase 3 on a robot that cannot be watched or reset by software: the real Nao over LoLA. Every
// run goes through run_policy, so through the safety layer (joint and velocity limits, the
// stiffness ramps, the safe state on a fall, a lost or malformed stream, a low battery): the
// cycle plays with the teacher's correction applied, and <t, S, C> is recorded as on the
// simulated robot. Between runs the robot rests at stiffness 0 (after a fall someone puts it
// back in its crouch) and the teacher is asked, through `wait`, whether another run begins.
struct RobotDemonstrateSpec {
  double minutes = 18.0;  // walking time of the session, summed over its runs
  int smoothing_window = 5;
  CyclePlayer::Options playback;
  RunOptions run;  // the safety layer's configuration and the LEDs; `stop` is the loop's own
};

// Asked with the robot at rest before each run: whether a run begins (false: the session ends).
using WaitForRun = std::function<bool()>;

struct RobotDemonstration {
  std::vector<RunSummary> summaries;  // how each run ended, one per run of the recording
};

// Runs until the session's minutes are walked, the teacher ends the session (or the recording),
// `wait` returns false, a stop signal comes, or a fault other than a fall ends a run (a lost
// stream does not come back by itself). A run ends at the teacher's kEndRun, at a fall (the
// safe state; its points carry their time to the fall) or at the session's time; the robot then
// ramps down before `wait` is asked. DemonstrationRun::distance_m is NaN: nobody measures it.
// Throws InputError for an empty cycle or a spec out of range.
DemonstrationRecording record_demonstrations_on_robot(
    RobotInterface& robot, const WalkCycle& cycle, teacher::Teacher& teacher,
    const NaoKinematics& kinematics, const RobotDemonstrateSpec& spec, const WaitForRun& wait,
    const DemonstrateObserver& observe = {}, RobotDemonstration* how = nullptr);
HipDemonstrationRecording record_joint_demonstrations_on_robot(
    RobotInterface& robot, const WalkCycle& cycle, teacher::HipTeacher& teacher,
    const RobotDemonstrateSpec& spec, const WaitForRun& wait,
    const DemonstrateObserver& observe = {}, RobotDemonstration* how = nullptr);

// What a person at the handles does between two runs on the real robot: the teacher is asked
// for corrections (which go nowhere) every `poll_s` of wall time, so that it keeps reading its
// hands (a neutral pose taken, A, Home), until it asks for a run's end (A: the next run begins,
// true), for the session's or the recording's end, or a stop signal comes (false). The
// teacher is reset first and, when a run begins, again: its clock goes on through the wait.
bool wait_for_teacher(teacher::Teacher& teacher, double poll_s = 0.02);
bool wait_for_teacher(teacher::HipTeacher& teacher, double poll_s = 0.02);

}  // namespace gaitcoach::controller
