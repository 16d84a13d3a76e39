#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reports/figures.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// The figures of a pipeline run beyond the distance box plot and the sensor model (figures.hpp),
// composed from the same primitives over plain data. Each returns the drawing and the CSV of
// exactly what it draws; write_figure() writes both. Bad input throws InputError naming the
// figure and the series before anything is drawn.

// The RoboCup paper's Fig. 3: one joint's command and the trajectory it actually followed
// (circles and triangles), and below it the tracking error actual - command.
// CSV (time_series_figure's): panel,series,time_s,value.
struct JointTrace {
  std::string joint;  // "LAnkleRoll"
  std::vector<double> time_s;
  std::vector<double> command_rad;
  std::vector<double> actual_rad;
};
FigureData joint_tracking_figure(const JointTrace& trace, const std::string& title);

// The RoboCup paper's Fig. 4: accelerometer traces of walks, one panel each ("stable walk",
// "losing balance"), X and Y (the papers' S) in the same colours in every panel.
// CSV: panel,series,time_s,value.
struct AccelerometerTrace {
  std::string title;
  std::vector<double> time_s;
  std::vector<double> acc_x_mps2;
  std::vector<double> acc_y_mps2;
};
FigureData accelerometer_figure(const std::vector<AccelerometerTrace>& traces,
                                const std::string& title);

// The RoboCup paper's Fig. 6: the hip roll commands of the initial and the advised cycle over
// the walk cycle, one panel per joint, in the open-loop and advised policy colours.
// CSV: panel,series,time_s,value (time_s holding the timestep).
struct HipRollCycles {
  std::vector<double> initial_timestep, advised_timestep;
  std::vector<double> initial_left_rad, initial_right_rad;
  std::vector<double> advised_left_rad, advised_right_rad;
};
FigureData hip_roll_figure(const HipRollCycles& cycles, const std::string& title);

// The demonstration set: each foot correction against the smoothed accelerometer reading on its
// axis (X corrections against AccX, Y corrections against AccY), one panel per correction,
// coloured by the quarter of the walk cycle the point was recorded in. More than max_points
// points are thinned to every k-th (the CSV holds the points drawn).
// CSV: panel,sensor_mps2,correction_mm,t,cycle_quarter.
struct DemonstrationPoints {
  int T = 0;  // timesteps of the cycle, for the cycle quarter
  std::vector<double> t;
  std::vector<double> acc_x_mps2, acc_y_mps2;
  std::vector<double> left_x_mm, left_y_mm, right_x_mm, right_y_mm;
};
FigureData demonstration_figure(const DemonstrationPoints& points, const std::string& title,
                                std::size_t max_points = 20000);

// The advice rounds of phase 2: the median distance of each round, the advice tried beside its
// point, kept advice as filled circles joined by the walk's progress, rejected as crosses.
// CSV: round,operator,value,unit,median_cm,kept.
struct AdviceRoundPoint {
  int round = 0;
  std::string op;  // "ScaleSwing"; empty for the initial cycle
  double value = 0.0;
  std::string unit;
  double median_cm = 0.0;
  bool kept = false;
};
FigureData advice_rounds_figure(const std::vector<AdviceRoundPoint>& rounds,
                                const std::string& title, double course_cm = 0.0);

// Per trial of one evaluation, the torso's path on the floor (forward along the course against
// lateral), all trials overlaid in the policy's colour; a fall point as a cross labelled with the
// trial's index, a finished trial's end as a circle; the course end as a dashed line.
// CSV: trial,seed,time_s,x_cm,y_cm,end (1 on a trial's last point),fell.
struct TorsoPath {
  int index = 0;
  std::uint64_t seed = 0;
  bool fell = false;
  std::vector<double> time_s;
  std::vector<double> x_cm;  // forward, from the start
  std::vector<double> y_cm;  // lateral, from the start
};
FigureData torso_path_figure(const std::string& policy, const std::vector<TorsoPath>& paths,
                             double course_cm, const std::string& title);

}  // namespace gaitcoach::reports
