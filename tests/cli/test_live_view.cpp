#include "controller/cli/live_view.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "controller/playback/playback.hpp"
#include "robot/model.hpp"
#include "tests/support/http_get.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// The picture a person teaching the simulated robot sees: fetched from the view's server over
// loopback, a JPEG of the film's two views, not a blank.
TEST(LiveView, ServesTheSimulatedRobotAsAMotionJpegStream) {
  const RobotModel& model = builtin_nao_model();
  const film::FrameStyle style{160, 190, 300.0, 0.2, 0.28, 1};
  cli::LiveView view(0, model, style);
  ASSERT_GT(view.port(), 0);
  cli::ViewedRobot robot(std::make_unique<SimRobot>(model, SimConfig{}), view);
  std::atomic<bool> done{false};
  std::thread sim([&] {
    // Standing, at about real time: every read is offered; the view takes one every 50 ms.
    for (int k = 0; k < 400 && !done.load(); ++k) {
      const SensorFrame f = robot.read();
      robot.write(full_stiffness(SimRobot::standing_posture()));
      (void)f;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const std::string stream = testing::http_get(view.port(), "/stream.mjpg", 3 * 20000, 20.0);
  const std::string page = testing::http_get(view.port(), "/", 1 << 20);
  done.store(true);
  sim.join();
  EXPECT_NE(page.find("src=\"/stream.mjpg\""), std::string::npos) << page;
  const auto parts = testing::multipart_parts(stream);
  ASSERT_GE(parts.size(), 2u) << stream.substr(0, 300);
  const cv::Mat image = cv::imdecode(
      std::vector<unsigned char>(parts.back().begin(), parts.back().end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.size(), film::frame_size(style));
  // The robot is drawn: the picture is not one colour.
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0], 10.0);
  EXPECT_GE(view.rendered(), 2);
}

}  // namespace
}  // namespace gaitcoach
