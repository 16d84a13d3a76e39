#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "reports/ortho_render.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports::film {

// One moment of a trial as the film shows it: the robot's shapes in the world, where the torso
// is, and the numbers overlaid on the picture.
struct Frame {
  long cycle = 0;
  double time_s = 0.0;
  double distance_cm = 0.0;  // along the course since the start
  bool fallen = false;
  Eigen::Vector3d torso_m = Eigen::Vector3d::Zero();  // the cameras follow it
  std::vector<render::Shape> shapes;
};

struct FrameStyle {
  int view_width_px = 240;  // each of the two views
  int view_height_px = 280;
  double px_per_m = 400.0;
  double elevation_rad = 0.2;  // the cameras look down this much, so the floor grid shows
  double look_at_height_m = 0.28;
  int supersample = 2;
};

// The side view (left) and the front view (right) of one frame under a band with the time, the
// distance and, once the robot has fallen, "FALLEN"; the view names in the views' corners.
cv::Mat frame_image(const Frame& frame, const FrameStyle& style = {});
int frame_header_px(const FrameStyle& style);  // the band's height
cv::Size frame_size(const FrameStyle& style);  // of frame_image's pictures

struct FilmstripOptions {
  std::string title;  // above the frames
  std::string subtitle;
  int columns = 6;
  FrameStyle frame;
};

// The frames in a grid, in time order, left to right, top to bottom. Throws InputError when
// there are no frames.
cv::Mat filmstrip(const std::vector<Frame>& frames, const FilmstripOptions& options = {});
void write_filmstrip(const std::filesystem::path& png_path, const std::vector<Frame>& frames,
                     const FilmstripOptions& options = {});

// A video of frames through OpenCV's VideoWriter, Motion-JPEG in an AVI container (a codec every
// OpenCV build writes). Frames go to a temporary file beside `path` that finish() renames into
// place; a writer destroyed before finish() removes it. Throws InputError when the path does not
// end in .avi or the file cannot be opened for writing.
class VideoFile {
 public:
  VideoFile(const std::filesystem::path& path, double fps, cv::Size frame_size_px);
  ~VideoFile();
  VideoFile(const VideoFile&) = delete;
  VideoFile& operator=(const VideoFile&) = delete;
  void add(const cv::Mat& frame);  // resized to the frame size if it differs
  long frames() const { return frames_; }
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long frames_ = 0;
};

}  // namespace gaitcoach::reports::film
