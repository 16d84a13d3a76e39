#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/uses.hpp"
#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"

namespace gaitcoach::controller {

// A run that did not end in a fall: its points are infinitely far from a fall.
inline constexpr double kNoFall = std::numeric_limits<double>::infinity();

// One point of phase 3's demonstration data, the papers' tuple <t, S, C> (RoboCup paper, Section
// 2.5), with what the selection of good examples needs to know about where it came from. C is in
// the interface the teacher corrected through (teacher_bot/teacher.hpp): the feet
// (Demonstration) or the hip joints (HipDemonstration).
template <typename Correction>
struct DemonstrationPoint {
  int t = 0;                        // position in the walk cycle when C was received
  std::array<double, 2> sensors{};  // S = {AccX, AccY}, smoothed by a running mean, m/s^2
  // {AccX, AccY} as read, before smoothing (NaN in files written before they were kept): S can
  // be smoothed again over another window (resmoothed).
  std::array<double, 2> raw{NAN, NAN};
  Correction correction;            // C
  int session = 0;                  // demonstration session
  int run = 0;                      // a fall ends a run; the session goes on with a new one
  double time_s = 0.0;              // since the run began
  double time_to_fall_s = kNoFall;  // from this point to the fall that ended its run
};
// The RoboCup paper's: C = {C_X^left, C_Y^left, C_X^right, C_Y^right}, each sole moved along the
// torso's X and Y, mm.
using Demonstration = DemonstrationPoint<FootCorrection>;
// The AAMAS paper's: C = the offsets of the hip roll and hip pitch joints of each leg, rad.
using HipDemonstration = DemonstrationPoint<HipCorrection>;

// The point a teaching loop records in a control cycle: C received at cycle position t, with S
// (smoothed) and the raw readings it was smoothed from, in run `run` of `session`, time_s into
// the run; its time to a fall is filled in once the run ends (mark_fall).
template <typename Correction>
DemonstrationPoint<Correction> recorded_point(int t, const std::array<double, 2>& sensors,
                                              const std::array<double, 2>& raw,
                                              const Correction& correction, int session, int run,
                                              double time_s) {
  DemonstrationPoint<Correction> d;
  d.t = t;
  d.sensors = sensors;
  d.raw = raw;
  d.correction = correction;
  d.session = session;
  d.run = run;
  d.time_s = time_s;
  return d;
}

struct DemonstrationSet {
  std::vector<Demonstration> points;  // in recording order
  std::size_t size() const { return points.size(); }
};

// How fast the teacher's correction typically moved when it moved: the median over every pair of
// consecutive points of the same run of |C_k(i+1) - C_k(i)| / (time_s(i+1) - time_s(i)), the
// four axes pooled, leaving out the axes that did not move (mm/s). NaN when nothing moved.
double median_correction_speed_mm_per_s(const DemonstrationSet& set);

// Fills time_to_fall_s of every point of (session, run) from the time the run fell.
void mark_fall(DemonstrationSet& set, int session, int run, double fall_time_s);

// demonstrations.csv: t, acc_x_mps2, acc_y_mps2, left_x_mm, left_y_mm, right_x_mm, right_y_mm,
// session, run, time_s, time_to_fall_s ("inf" for a run that did not fall), acc_x_raw_mps2,
// acc_y_raw_mps2 (the readings before smoothing; a file without them reads as NaN there).
// Written atomically.
void write_demonstrations_csv(const std::filesystem::path& path, const DemonstrationSet& set);
// Throws InputError naming the file, line and column for a missing file or column, a cell that
// is not a number, a non-finite value (but time_to_fall_s may be inf), a t, session or run that
// is not a non-negative whole number, or a negative time. With T > 0, t must also be < T.
DemonstrationSet read_demonstrations_csv(const std::filesystem::path& path, int T = 0);

// The same points with S smoothed again from their raw readings over `window` control cycles, run
// by run in time order, as a SensorSmoother fed each run's readings from its first point. The
// live loop's running mean also holds the readings of the start-up blend, which were not
// recorded: the first window - 1 points of each run average fewer readings (docs/deviations.md,
// "The smoothing window"). Throws InputError for a point without raw readings or a window < 1.
DemonstrationSet resmoothed(const DemonstrationSet& set, int window);
std::vector<HipDemonstration> resmoothed(const std::vector<HipDemonstration>& points, int window);

// joint_demonstrations.csv: t, acc_x_mps2, acc_y_mps2, left_hip_roll_rad, left_hip_pitch_rad,
// right_hip_roll_rad, right_hip_pitch_rad, session, run, time_s, time_to_fall_s; written
// atomically, read with the same checks as demonstrations.csv.
void write_joint_demonstrations_csv(const std::filesystem::path& path,
                                    const std::vector<HipDemonstration>& points);
std::vector<HipDemonstration> read_joint_demonstrations_csv(const std::filesystem::path& path,
                                                            int T = 0);

// Which handles the teacher corrected through: the RoboCup paper's foot displacements or the
// AAMAS paper's hip joint offsets.
enum class DemoInterface { kFeet, kJoints };
std::string to_string(DemoInterface interface);  // "feet", "joints"

// A DEMO_DIR, what `gaitcoach demonstrate` writes and `gaitcoach train` reads:
//   demonstrations.csv        every recorded point, in recording order (feet)
//   joint_demonstrations.csv  the same, for a demonstration through the joints
//   demo.json                 {"cycle_dir": the cycle directory played (relative paths are
//                              taken from DEMO_DIR), "interface": "feet" or "joints" (no
//                              "interface": feet), "points", "sessions", "runs", "falls", plus
//                              whatever the recorder adds (teacher, seed, minutes, ...)}
struct DemoDirectory {
  DemoInterface interface = DemoInterface::kFeet;
  DemonstrationSet demonstrations;                     // feet
  std::vector<HipDemonstration> joint_demonstrations;  // joints
  std::filesystem::path cycle_dir;                     // as written in demo.json
  nlohmann::json info = nlohmann::json::object();
};

// Writes into a temporary directory beside `dir` and renames it into place. The counts in
// demo.json are computed from the points.
void save_demo_directory(const std::filesystem::path& dir, const DemoDirectory& demo);
// Throws InputError for a missing folder or file, demo.json without a string cycle_dir, with an
// unknown "interface" or whose "points" disagrees with the CSV (a truncated file), and every
// error of the CSV reader.
DemoDirectory load_demo_directory(const std::filesystem::path& dir);
// The running mean's window (control cycles) the demonstrations' S was smoothed with: demo.json's
// smoothing_window, SensorSmoother::kDefaultWindow when an older demo.json has none. Throws
// InputError naming the file for one that is not a positive integer.
int demonstration_smoothing_window(const DemoDirectory& demo, const std::filesystem::path& dir);
// cycle_dir resolved against the demo directory when relative.
std::filesystem::path resolved_cycle_dir(const std::filesystem::path& demo_dir,
                                         const DemoDirectory& demo);

// The RoboCup paper kept 19 428 of 53 014 points, "about 373 walk cycles", chosen by eye "based
// on the changes in the sensory readings towards the recovery of the balance". A rule stands in
// for the eye (docs/deviations.md, "Selection of good examples"). With the deviation of a point
// D = |(S - mu(t)) / sigma(t)| (the Euclidean norm over AccX and AccY of each reading's distance
// from the stable walk's mean in its own standard deviations, sigma floored at sigma_floor):
//
// kCycles, the default, selects whole cycles as the paper did: each run is cut into its walk
// cycles (a new one each time t wraps), and a cycle is kept, every point of it, when
//   1. the teacher corrected in it (some correction not zero; keep_zero_corrections),
//   2. the mean of D over it >= min_deviation_sigma: the robot was off its stable walk,
//   3. the run does not fall within no_fall_s of the cycle's last point,
//   4. the mean of D over the next cycle of the run <= (1 - min_recovery) times this one's: the
//      readings came back toward mu(t). A cycle not followed by one of at least half a cycle's
//      points cannot be judged and is dropped.
// kPoints, the rules before issue 19, judges each point k alone: 1. as above for its own
// correction, 2. D(k) >= min_deviation_sigma, 4. no fall within no_fall_s of k, and 3. at the
// first point k' of the run at least horizon_cycles of a cycle later, D(k') <= (1 -
// min_recovery) D(k); a point whose run ends before its horizon is dropped.
// mu and sigma are of the stable walk's readings smoothed as S was (gate_model): a model of the
// raw readings would measure each point's cycle position more than its deviation.
enum class SelectionRule { kCycles, kPoints };
std::string to_string(SelectionRule rule);                          // "cycles", "points"
SelectionRule selection_rule_from_string(const std::string& word);  // throws InputError

struct SelectionOptions {
  SelectionRule rule = SelectionRule::kCycles;
  double horizon_cycles = 0.25;  // kPoints only
  double min_recovery = 0.25;
  double min_deviation_sigma = 1.0;
  double no_fall_s = 1.0;
  double sigma_floor = 0.02;  // m/s^2, the simulated accelerometer's noise sigma
  bool keep_zero_corrections = false;
};

// Counts of points; for kCycles each dropped cycle's points count under the rule that dropped it.
struct SelectionReport {
  std::string rule = "cycles";
  std::size_t total = 0;
  std::size_t kept = 0;
  std::size_t cycles = 0;  // kCycles: the cycles judged, and kept
  std::size_t cycles_kept = 0;
  std::size_t zero_correction = 0;  // dropped by rule 1
  std::size_t near_mean = 0;        // dropped by rule 2
  std::size_t no_recovery = 0;      // dropped by rule 3
  std::size_t before_fall = 0;      // dropped by rule 4
  std::size_t unjudged = 0;         // the run ended before the horizon
  nlohmann::json to_json() const;
};

struct Selection {
  DemonstrationSet kept;  // in recording order
  SelectionReport report;
};

// Works on a recorded sequence in recording order (points of one run in time order; runs may
// follow one another). `timestep_s` is the walk cycle's, for the horizon in seconds. Throws
// InputError when a point's t is outside the sensor model or the options are out of range.
Selection select_good_examples(const DemonstrationSet& recorded, const SensorModel& model,
                               double timestep_s, const SelectionOptions& options = {});

nlohmann::json to_json(const SelectionOptions& options);
// The options as to_json wrote them into policy.json (a missing "rule": kPoints, the only rule
// before issue 19; a missing field: its default). Throws InputError starting with `where`.
SelectionOptions selection_options_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace gaitcoach::controller
