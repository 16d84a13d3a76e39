#include "reports/mjpeg_server.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "robot/error.hpp"
#include "tests/support/http_get.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

cv::Mat picture(int shade) {
  cv::Mat m(120, 200, CV_8UC3, cv::Scalar(shade, 80, 255 - shade));
  cv::rectangle(m, {20, 20}, {60, 60}, cv::Scalar(255, 255, 255), cv::FILLED);
  return m;
}

TEST(MjpegServer, ServesThePageAndAStreamOfJpegPartsOnLoopback) {
  MjpegServer server(0, "<html><img src=\"/stream.mjpg\"></html>", 50.0);
  ASSERT_GT(server.port(), 0);
  const std::string page = testing::http_get(server.port(), "/", 1 << 20);
  EXPECT_EQ(page.rfind("HTTP/1.0 200 OK", 0), 0u) << page;
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos);
  EXPECT_NE(page.find("<img src=\"/stream.mjpg\">"), std::string::npos);
  EXPECT_NE(testing::http_get(server.port(), "/frame.jpg", 1 << 20).find("503"), std::string::npos);
  EXPECT_NE(testing::http_get(server.port(), "/nothing", 1 << 20).find("404 Not Found"),
            std::string::npos);

  // A publisher at about 50 pictures a second while a client reads the stream.
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int k = 0; !done.load() && k < 500; ++k) {
      server.publish(picture(k % 2 == 0 ? 40 : 200));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string stream = testing::http_get(server.port(), "/stream.mjpg", 60000, 10.0);
  done.store(true);
  publisher.join();
  EXPECT_NE(stream.find("Content-Type: multipart/x-mixed-replace; boundary=frame"),
            std::string::npos)
      << stream.substr(0, 200);
  const auto parts = testing::multipart_parts(stream);
  ASSERT_GE(parts.size(), 2u);
  for (const std::string& jpeg : parts) {
    const cv::Mat image =
        cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, 200);
    EXPECT_EQ(image.rows, 120);
    const cv::Vec3b white = image.at<cv::Vec3b>(40, 40);
    EXPECT_GT(white[0], 230);
  }
  const std::string one = testing::http_get(server.port(), "/frame.jpg", 1 << 20);
  EXPECT_NE(one.find("Content-Type: image/jpeg"), std::string::npos);
  EXPECT_GT(server.published(), 1);
}

TEST(MjpegServer, APortInUseIsBadInput) {
  MjpegServer first(0, "");
  EXPECT_THROW(MjpegServer(first.port(), ""), InputError);
  EXPECT_THROW(MjpegServer(70000, ""), InputError);
}

}  // namespace
}  // namespace gaitcoach
