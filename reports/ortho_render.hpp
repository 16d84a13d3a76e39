#pragma once

#include <Eigen/Geometry>
#include <vector>

#include <opencv2/core.hpp>

#include "reports/uses.hpp"

namespace gaitcoach::reports::render {

// A small software renderer for filmstrips of trials: solid shapes in world poses, seen through
// an orthographic camera, ray-cast per pixel into a depth buffer and shaded by their surface
// normal. No GUI and no GPU, so it runs wherever the tests run. World frame: x forward along the
// course, y to the robot's left, z up, metres.

struct Shape {
  enum class Kind { kBox, kSphere, kCapsule, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape frame in the world
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();    // full extents of a box
  double radius_m = 0.0;                                   // sphere, capsule, cylinder
  double length_m = 0.0;            // along the local z axis; a capsule's between its cap centres
  cv::Scalar color{170, 170, 170};  // BGR, lit from the front
};

// Orthographic camera: the image centre looks at `target_m` along `forward` (into the scene),
// with `up` the image's up direction; right = forward x up.
struct Camera {
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitY();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double px_per_m = 400.0;
  int width_px = 320;
  int height_px = 320;

  // From the robot's right side (looking along +y): the course runs to the right of the image.
  // elevation_rad > 0 looks down on the floor a little, so its grid shows.
  static Camera side(const Eigen::Vector3d& target_m, double elevation_rad, double px_per_m,
                     int width_px, int height_px);
  // From in front of the robot (looking along -x): the robot's left is on the image's right.
  static Camera front(const Eigen::Vector3d& target_m, double elevation_rad, double px_per_m,
                      int width_px, int height_px);

  Eigen::Vector3d right() const { return forward.cross(up); }
  // Sub-pixel image position (column, row) of a world point; rows grow downwards.
  cv::Point2d project(const Eigen::Vector3d& p_m) const;
};

struct RenderStyle {
  cv::Scalar background_top{250, 244, 238};
  cv::Scalar background_bottom{236, 226, 216};
  bool floor = true;
  double floor_z_m = 0.0;
  cv::Scalar floor_color{196, 214, 200};
  cv::Scalar grid_color{150, 170, 155};
  cv::Scalar major_grid_color{90, 110, 95};
  double grid_step_m = 0.1;
  int major_every = 10;  // a darker line every this many grid steps (1 m)
  double grid_line_width_m = 0.004;
  // The direction the light travels: from above, in front of the robot and on its right, so
  // the faces both cameras see are lit.
  Eigen::Vector3d light_dir = Eigen::Vector3d(-0.5, 0.6, -0.8);
  double ambient = 0.35;
  int supersample = 2;  // rays per pixel per axis, averaged down: smooth edges
};

// Renders the shapes. Throws InputError for a camera with a non-positive size or scale, or a
// shape with a negative or non-finite dimension.
cv::Mat render(const std::vector<Shape>& shapes, const Camera& camera,
               const RenderStyle& style = {});

}  // namespace gaitcoach::reports::render
