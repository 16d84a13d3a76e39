#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robot/observation.hpp"
#include "teacher_bot/uses.hpp"

namespace gaitcoach::teacher {

// Which way the robot went down, as the teacher saw it.
enum class SeenFall { kNone, kForward, kBackward, kLeft, kRight };
std::string to_string(SeenFall fall);

// What the teacher took away from watching one execution of a walk cycle: the numbers a person
// standing by the field would remember.
struct SeenTrial {
  double distance_m = 0.0;  // along the field (world X) from where the trial started
  bool fell = false;
  SeenFall fall = SeenFall::kNone;
  // Amplitude of the torso's side-to-side motion about its drifting course.
  double lateral_sway_m = 0.0;
  // Amplitude of the torso's fore-and-aft rocking about its usual lean.
  double pitch_sway_rad = 0.0;
  // Times a foot caught the floor: a swing foot that touched down only for an instant, or a
  // foot that dragged along the floor.
  int stumbles = 0;
  // How the walk looked while it went well: the torso's mean roll and pitch over walking_s
  // seconds, from the end of the start (Options::settle_s) to before_fall_s before a fall (or
  // to the end). 0 when walking_s is 0.
  double walking_s = 0.0;
  double walking_roll_rad = 0.0;
  double walking_pitch_rad = 0.0;
};

// The torso's mean tilt over the walking seconds of several trials.
struct WalkingTilt {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double seconds = 0.0;
};

// A few seeded executions of the same cycle.
struct SeenExecution {
  std::vector<SeenTrial> trials;
  // Throws InputError when there are no trials.
  double median_distance_m() const;
  // What the walk looks like going well, every trial weighted by its walking seconds; nullopt
  // when no trial walked well for any time.
  std::optional<WalkingTilt> walking_tilt() const;
};

// The teacher's eyes over one trial: handed the observation of every control cycle, it keeps the
// few numbers of a SeenTrial. Knows nothing but Observation.
class TrialWatcher {
 public:
  struct Options {
    // The torso's course and usual lean are followed over about this long; what moves faster
    // is sway.
    double trend_s = 1.0;
    // A swing foot's touch shorter than this is a catch, not a step.
    double catch_touch_s = 0.06;
    // A foot on the floor moving faster than this is dragging.
    double drag_speed_mps = 0.15;
    // The walking posture leaves out the start from standing, this long, and the seconds
    // before a fall, when the walk is already going wrong.
    double settle_s = 2.0;
    double before_fall_s = 2.0;
  };
  TrialWatcher();
  explicit TrialWatcher(Options options);

  void see(const Observation& seen);
  SeenTrial summary() const;

 private:
  struct FootState {
    bool contact = false;
    bool dragging = false;
    double touch_start_s = 0.0;
    Eigen::Vector3d sole_m = Eigen::Vector3d::Zero();
  };
  void see_foot(FootState& foot, bool contact, const Eigen::Vector3d& sole_m, double time_s,
                double dt_s);

  Options options_;
  std::optional<Observation> first_;
  double last_time_s_ = 0.0;
  double trend_y_m_ = 0.0;
  double trend_pitch_rad_ = 0.0;
  double sum_sq_y_m2_ = 0.0;
  double sum_sq_pitch_rad2_ = 0.0;
  long samples_ = 0;
  // The tilt summed over quarter seconds since the first observation, for the walking posture.
  struct TiltBin {
    double roll_sum = 0.0;
    double pitch_sum = 0.0;
    double seconds = 0.0;
    long samples = 0;
  };
  std::vector<TiltBin> tilt_bins_;
  FootState left_;
  FootState right_;
  SeenTrial trial_;
};

}  // namespace gaitcoach::teacher
