#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "controller/cli/uses.hpp"
#include "controller/study/run_report.hpp"
#include "reports/filmstrip.hpp"
#include "robot/model.hpp"
#include "sim/sim_config.hpp"

namespace gaitcoach::cli {

// Filming a trial of an evaluation: trial I is re-simulated from what evaluation.json records
// (its seed, the cycle directory, the policy, the course, the uncertainty, the control and
// physics steps when recorded), so it is the same trial, and drawn from the simulated bodies'
// poses with the model's collision shapes.
struct TrialFilmOptions {
  int every_cycles = 25;                            // filmstrip: one frame every N control cycles
  std::optional<std::filesystem::path> png;         // the filmstrip
  std::optional<std::filesystem::path> video;       // .avi, Motion-JPEG, a frame every video_every
  int video_every = 0;                              // 0: the cycles of 1/25 s (real time at 25 fps)
  std::optional<std::filesystem::path> policy_dir;  // for learned policies, else evaluation.json's
  double max_time_s = 600.0;
  int columns = 6;
  film::FrameStyle strip_style;  // small frames
  film::FrameStyle video_style{480, 560, 800.0, 0.2, 0.28, 2};
  std::string title;  // empty: "POLICY, trial I (seed S)"
};

struct TrialFilm {
  std::string policy;
  std::uint64_t seed = 0;
  std::filesystem::path cycle_dir;
  double recorded_distance_cm = 0.0;  // what evaluation.json says
  double distance_cm = 0.0;           // what the re-simulation walked
  bool fell = false;
  double time_s = 0.0;
  long cycles = 0;
  int strip_frames = 0;
  long video_frames = 0;
  std::vector<TrialRecord> record;  // every cycle, with the sensors ("full")
};

// The render shapes of a robot in the given link poses (world frame): each link's collision
// shapes, coloured by body part (left side blue, right side orange).
std::vector<render::Shape> robot_shapes(
    const RobotModel& model, const std::vector<std::pair<std::string, Eigen::Isometry3d>>& poses);

// Throws InputError for a missing or bad evaluation, an index out of range, a cycle directory
// that cannot be found, or a file that cannot be written.
TrialFilm film_trial(const std::filesystem::path& evaluation_dir, int index,
                     const RobotModel& model, const SimConfig& config,
                     const TrialFilmOptions& options);

// The filmer the report uses: filmstrips only, small frames.
TrialFilmer sim_trial_filmer(const RobotModel& model, const SimConfig& config);

}  // namespace gaitcoach::cli
