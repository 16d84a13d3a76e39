#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "controller/demonstration/demonstration_set.hpp"
#include "controller/playback/playback.hpp"
#include "controller/uses.hpp"
#include "robot/kinematics.hpp"
#include "robot/observation.hpp"
#include "teacher_bot/seen_trial.hpp"
#include "teacher_bot/teacher.hpp"

namespace gaitcoach::controller {

// Phase 3's demonstration sessions (RoboCup paper, section 2.5; two sessions of about 18
// minutes there).
struct DemonstrateSpec {
  int sessions = 1;
  double minutes = 18.0;   // simulated minutes of each session
  std::uint64_t seed = 1;  // the k-th run of the whole recording runs on seed + k
  // A run that reaches the end of the field ends there: the teacher picks the robot up and
  // starts again, as on the paper's 11.3 m field.
  double course_m = 11.3;
  int smoothing_window = 5;  // control cycles of the running mean
  CyclePlayer::Options playback;
};

// How one run of a session went.
struct DemonstrationRun {
  int session = 0;
  int run = 0;  // within its session
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;  // along the field (world X)
  bool fell = false;
  double fall_time_s = kNoFall;  // since the run began
  bool reached_course_end = false;
  bool ended_by_teacher = false;  // the teacher ended it (a person's A or Home, a replay's end)
  long points = 0;
};

// How many of the runs fell.
int falls(const std::vector<DemonstrationRun>& runs);

struct DemonstrationRecording {
  DemonstrationSet demonstrations;  // in recording order
  std::vector<DemonstrationRun> runs;
  int falls() const { return controller::falls(runs); }
};

// A recording through the AAMAS paper's interface (hip joint offsets).
struct HipDemonstrationRecording {
  std::vector<HipDemonstration> demonstrations;  // in recording order
  std::vector<DemonstrationRun> runs;
  int falls() const { return controller::falls(runs); }
};

// Called after every run: the session, the simulated seconds of it used so far, its budget,
// and the points recorded so far.
using DemonstrateProgress =
    std::function<void(int session, double used_s, double budget_s, std::size_t points)>;

// One control cycle of a recording, as the person at the handles would want to see it.
struct DemonstrateCycle {
  int session = 0;
  int run = 0;
  double time_s = 0.0;                 // since the run began
  int t = -1;                          // the cycle position, -1 while coming from standing
  std::array<double, 2> sensors{};     // S, smoothed
  std::array<double, 4> correction{};  // the teacher's, in its interface's units (mm or rad)
};
// Called after every control cycle's write. May be empty.
using DemonstrateObserver = std::function<void(const DemonstrateCycle&)>;

// The recording loop. Each session plays `cycle` with a CyclePlayer on robots from `factory`;
// every control cycle it reads the sensors, smooths AccX/AccY, asks the teacher for a correction
// given robot.observe(), applies it to the cycle's command through apply_foot_correction and
// writes it, and records <t, S, C> with the session, run and time. While the player is still
// coming from standing (no cycle position yet) the teacher watches but nothing is applied or
// recorded. A fall (or the end of the field) ends a run; the session goes on with a fresh robot
// and a reset teacher on the next seed until its simulated minutes are used up. Points of a run
// that fell carry their time to the fall. The teacher is reached only through Teacher; its
// request() after each correction can end the run (the next begins), the session or the whole
// recording early.
// Deterministic: same cycle, factory, teacher, spec give the same recording.
// Throws InputError for an empty cycle or a spec out of range.
DemonstrationRecording record_demonstrations(const WalkCycle& cycle, const RobotFactory& factory,
                                             teacher::Teacher& teacher,
                                             const NaoKinematics& kinematics,
                                             const DemonstrateSpec& spec,
                                             const DemonstrateProgress& progress = {},
                                             const DemonstrateObserver& observe = {});

// The same loop through the AAMAS paper's interface: the teacher's hip offsets are added to the
// cycle's hip roll and hip pitch commands (apply_hip_correction) and recorded as
// HipDemonstration points. The same runs, seeds, smoothing and recording rules.
HipDemonstrationRecording record_joint_demonstrations(const WalkCycle& cycle,
                                                      const RobotFactory& factory,
                                                      teacher::HipTeacher& teacher,
                                                      const DemonstrateSpec& spec,
                                                      const DemonstrateProgress& progress = {},
                                                      const DemonstrateObserver& observe = {});

// The DEMO_DIR of a recording: its points, `cycle_dir` as demo.json is to hold it, and demo.json's
// description (the teacher and its parameters, the spec, the control period, T, the simulated
// seconds, and every run's log).
DemoDirectory demo_directory(const DemonstrationRecording& recording,
                             const teacher::Teacher& teacher, const DemonstrateSpec& spec,
                             double control_dt_s, int T, const std::filesystem::path& cycle_dir);
DemoDirectory demo_directory(const HipDemonstrationRecording& recording,
                             const teacher::HipTeacher& teacher, const DemonstrateSpec& spec,
                             double control_dt_s, int T, const std::filesystem::path& cycle_dir);

// demo.json's teacher_watch: what the teacher watched of the walk before correcting it (runs, the
// first seed, and the walking seconds it took the walk's lean from: 0 when none walked well).
nlohmann::json teacher_watch_info(std::size_t runs, std::uint64_t first_seed,
                                  const std::optional<teacher::WalkingTilt>& tilt);

// `cycle_dir` as seen from `demo_dir` (demo.json's cycle_dir is read relative to the
// demonstration directory), or absolute when there is no relative path.
std::filesystem::path relative_cycle_dir(const std::filesystem::path& demo_dir,
                                         const std::filesystem::path& cycle_dir);

}  // namespace gaitcoach::controller
