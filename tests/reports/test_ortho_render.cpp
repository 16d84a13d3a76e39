#include "reports/ortho_render.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/videoio.hpp>

#include "reports/filmstrip.hpp"
#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

render::Shape box_at(const Eigen::Vector3d& centre_m, double size_m, cv::Scalar color) {
  render::Shape s;
  s.kind = render::Shape::Kind::kBox;
  s.pose = Eigen::Translation3d(centre_m) * Eigen::Isometry3d::Identity();
  s.box_size_m = Eigen::Vector3d::Constant(size_m);
  s.color = color;
  return s;
}

render::RenderStyle plain() {
  render::RenderStyle s;
  s.floor = false;
  s.supersample = 1;
  s.background_top = s.background_bottom = cv::Scalar(255, 255, 255);
  return s;
}

bool is_background(const cv::Vec3b& p) {
  return p == cv::Vec3b(255, 255, 255);
}

// Green dominates: the pixel shows the (green) box, shaded but not another colour.
bool is_green(const cv::Vec3b& p) {
  return p[1] > 60 && p[1] > p[0] + 40 && p[1] > p[2] + 40;
}

TEST(OrthoRender, SideViewDrawsABoxWhereItsFacesProject) {
  // 100 px per metre, 100x100 px, looking at (0, 0, 0.5) from the side: a 0.2 m cube centred
  // there covers columns and rows 40..59.
  const auto camera = render::Camera::side({0.0, 0.0, 0.5}, 0.0, 100.0, 100, 100);
  const cv::Mat img =
      render::render({box_at({0.0, 0.0, 0.5}, 0.2, cv::Scalar(0, 200, 0))}, camera, plain());
  ASSERT_EQ(img.size(), cv::Size(100, 100));
  for (int r : {40, 50, 59}) {
    for (int c : {40, 50, 59}) EXPECT_TRUE(is_green(img.at<cv::Vec3b>(r, c))) << r << "," << c;
  }
  for (int k : {38, 61}) {
    EXPECT_TRUE(is_background(img.at<cv::Vec3b>(50, k))) << "column " << k;
    EXPECT_TRUE(is_background(img.at<cv::Vec3b>(k, 50))) << "row " << k;
  }
}

TEST(OrthoRender, ForwardIsRightInTheSideViewAndLeftIsRightInTheFrontView) {
  // A box 0.3 m ahead of the target appears right of centre from the side; a box 0.3 m to the
  // robot's left appears right of centre from the front.
  const cv::Scalar green(0, 200, 0);
  const cv::Mat side =
      render::render({box_at({0.3, 0.0, 0.5}, 0.1, green)},
                     render::Camera::side({0, 0, 0.5}, 0.0, 100.0, 100, 100), plain());
  EXPECT_TRUE(is_green(side.at<cv::Vec3b>(50, 80)));
  EXPECT_TRUE(is_background(side.at<cv::Vec3b>(50, 20)));
  const cv::Mat front =
      render::render({box_at({0.0, 0.3, 0.5}, 0.1, green)},
                     render::Camera::front({0, 0, 0.5}, 0.0, 100.0, 100, 100), plain());
  EXPECT_TRUE(is_green(front.at<cv::Vec3b>(50, 80)));
  EXPECT_TRUE(is_background(front.at<cv::Vec3b>(50, 20)));
}

TEST(OrthoRender, TheNearerShapeHidesTheFartherOne) {
  // The side camera looks along +y: the box at y = -0.5 is in front of the one at y = +0.5.
  const cv::Scalar green(0, 200, 0), red(0, 0, 200);
  const auto camera = render::Camera::side({0, 0, 0.5}, 0.0, 100.0, 100, 100);
  for (bool near_first : {true, false}) {
    std::vector<render::Shape> shapes{box_at({0.0, -0.5, 0.5}, 0.2, green),
                                      box_at({0.0, 0.5, 0.5}, 0.4, red)};
    if (!near_first) std::swap(shapes[0], shapes[1]);
    const cv::Mat img = render::render(shapes, camera, plain());
    EXPECT_TRUE(is_green(img.at<cv::Vec3b>(50, 50))) << "drawing order must not matter";
    const cv::Vec3b edge = img.at<cv::Vec3b>(50, 35);  // only the big red box reaches here
    EXPECT_GT(edge[2], edge[1] + 40);
  }
}

TEST(OrthoRender, CapsuleHasRoundEndsAndIsShadedByItsNormal) {
  // A capsule along x (rotated from its local z): radius 0.1 m, 0.4 m between cap centres.
  render::Shape c;
  c.kind = render::Shape::Kind::kCapsule;
  c.pose =
      Eigen::Translation3d(0.0, 0.0, 0.5) * Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitY());
  c.radius_m = 0.1;
  c.length_m = 0.4;
  c.color = cv::Scalar(0, 200, 0);
  render::RenderStyle style = plain();
  style.light_dir = Eigen::Vector3d(0.0, 1.0, 0.0);  // from the camera
  const cv::Mat img =
      render::render({c}, render::Camera::side({0, 0, 0.5}, 0.0, 100.0, 100, 100), style);
  // Ends at x = +/-0.3 m (columns 20 and 80), round: the corner of the end's bounding square
  // stays background.
  EXPECT_TRUE(is_green(img.at<cv::Vec3b>(50, 22)));
  EXPECT_TRUE(is_green(img.at<cv::Vec3b>(50, 77)));
  EXPECT_TRUE(is_background(img.at<cv::Vec3b>(41, 21)));
  // Facing the camera and the light at its axis, edge-on at its rim: brighter in the middle.
  EXPECT_GT(img.at<cv::Vec3b>(50, 50)[1], img.at<cv::Vec3b>(41, 50)[1] + 30);
}

TEST(OrthoRender, FloorGridShowsBelowTheRobotWhenLookingDown) {
  render::RenderStyle style;
  style.supersample = 1;
  const auto camera = render::Camera::side({0.0, 0.0, 0.0}, 0.3, 200.0, 201, 201);
  const cv::Mat img = render::render({}, camera, style);
  // The centre pixel looks at the floor point (0, 0, 0): on the grid's major line x = 0.
  const cv::Vec3b centre = img.at<cv::Vec3b>(100, 100);
  // Ten pixels right and down: x = 0.05 m, y = 0.17 m, between grid lines (the centre row
  // itself runs along the major line y = 0).
  const cv::Vec3b off = img.at<cv::Vec3b>(110, 110);
  EXPECT_LT(centre[1], off[1] - 40) << "the major grid line is darker than the carpet";
  // The top of the image is beyond the floor strip: background.
  const cv::Vec3b top = img.at<cv::Vec3b>(2, 100);
  EXPECT_GT(top[0], 240);
}

TEST(OrthoRender, BadShapesAndCamerasAreRefused) {
  render::Shape s = box_at({0, 0, 0}, 0.1, cv::Scalar(0, 0, 0));
  s.box_size_m.x() = -1.0;
  EXPECT_THROW(render::render({s}, render::Camera::side({0, 0, 0}, 0, 100, 50, 50)), InputError);
  EXPECT_THROW(render::render({}, render::Camera::side({0, 0, 0}, 0, 0.0, 50, 50)), InputError);
  EXPECT_THROW(render::render({}, render::Camera::side({0, 0, 0}, 0, 100, 0, 50)), InputError);
}

film::Frame frame(double t, double x_m) {
  film::Frame f;
  f.time_s = t;
  f.distance_cm = 100.0 * x_m;
  f.torso_m = {x_m, 0.0, 0.3};
  f.shapes = {box_at({x_m, 0.0, 0.3}, 0.1, cv::Scalar(0, 200, 0))};
  return f;
}

TEST(Filmstrip, FramesAreSideAndFrontViewsInAGrid) {
  film::FrameStyle style;
  style.view_width_px = 100;
  style.view_height_px = 120;
  style.supersample = 1;
  const cv::Mat one = film::frame_image(frame(0.0, 0.0), style);
  const int header = film::frame_header_px(style);
  EXPECT_GT(header, 10);
  EXPECT_EQ(one.size(), cv::Size(200, 120 + header));
  EXPECT_EQ(film::frame_size(style), one.size());
  // The box the cameras follow (its centre 2 cm above the look-at height) sits at the middle of
  // each view, just above the view's centre row.
  EXPECT_TRUE(is_green(one.at<cv::Vec3b>(header + 55, 50)));
  EXPECT_TRUE(is_green(one.at<cv::Vec3b>(header + 55, 150)));

  std::vector<film::Frame> frames;
  for (int i = 0; i < 7; ++i) frames.push_back(frame(0.5 * i, 0.05 * i));
  film::FilmstripOptions o;
  o.columns = 3;
  o.frame = style;
  const cv::Mat strip = film::filmstrip(frames, o);
  EXPECT_EQ(strip.cols, 3 * 200 + 4 * 6);
  EXPECT_EQ(strip.rows, 3 * (120 + header) + 4 * 6);
  EXPECT_THROW(film::filmstrip({}, o), InputError);
}

TEST(Filmstrip, VideoIsAPlayableMotionJpegAvi) {
  const fs::path dir = testing::temp_dir("film-video");
  const fs::path path = dir / "trial.avi";
  film::FrameStyle style;
  style.view_width_px = 80;
  style.view_height_px = 96;
  style.supersample = 1;
  {
    film::VideoFile video(path, 25.0, film::frame_size(style));
    for (int i = 0; i < 5; ++i) video.add(film::frame_image(frame(0.04 * i, 0.01 * i), style));
    EXPECT_FALSE(fs::exists(path)) << "the video appears only when it is complete";
    video.finish();
  }
  ASSERT_TRUE(fs::is_regular_file(path));
  cv::VideoCapture in(path.string());
  ASSERT_TRUE(in.isOpened());
  cv::Mat f;
  int n = 0;
  while (in.read(f)) {
    EXPECT_EQ(f.size(), film::frame_size(style));
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1)
      << "no temporary file left behind";
}

TEST(Filmstrip, AnUnfinishedVideoLeavesNothing) {
  const fs::path dir = testing::temp_dir("film-video-unfinished");
  {
    film::VideoFile video(dir / "trial.avi", 25.0, cv::Size(64, 48));
    video.add(cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_THROW(film::VideoFile(dir / "trial.mp4", 25.0, cv::Size(64, 48)), InputError);
}

}  // namespace
}  // namespace gaitcoach
