#include "reports/filmstrip.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "reports/png_write.hpp"
#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports::film {
namespace {

const cv::Scalar kText(40, 40, 40);
const cv::Scalar kFallen(30, 30, 200);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Text on a translucent white plate, so it reads over the floor and the robot alike.
void label(cv::Mat& img, const std::string& s, cv::Point org, double scale, int thickness,
           const cv::Scalar& color) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &baseline);
  const cv::Rect plate =
      cv::Rect(org.x - 3, org.y - size.height - 3, size.width + 6, size.height + baseline + 5) &
      cv::Rect(0, 0, img.cols, img.rows);
  if (!plate.empty()) {
    cv::Mat roi = img(plate);
    cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
    cv::addWeighted(white, 0.7, roi, 0.3, 0.0, roi);
  }
  cv::putText(img, s, org, kFont, scale, color, thickness, cv::LINE_AA);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

namespace {
double text_scale(const FrameStyle& style) {
  return std::clamp(style.view_height_px / 500.0, 0.38, 0.8);
}
}  // namespace

int frame_header_px(const FrameStyle& style) {
  int baseline = 0;
  const double scale = text_scale(style);
  const cv::Size s = cv::getTextSize("t 0.0 s", kFont, scale, scale > 0.6 ? 2 : 1, &baseline);
  // Motion-JPEG codes whole 2x2 chroma blocks: a frame of odd height comes back a row short.
  const int header = s.height + baseline + 10;
  return (header + style.view_height_px) % 2 == 0 ? header : header + 1;
}

cv::Size frame_size(const FrameStyle& style) {
  return {2 * style.view_width_px, style.view_height_px + frame_header_px(style)};
}

cv::Mat frame_image(const Frame& frame, const FrameStyle& style) {
  const Eigen::Vector3d target(frame.torso_m.x(), frame.torso_m.y(), style.look_at_height_m);
  render::RenderStyle rs;
  rs.supersample = style.supersample;
  const cv::Mat side =
      render::render(frame.shapes,
                     render::Camera::side(target, style.elevation_rad, style.px_per_m,
                                          style.view_width_px, style.view_height_px),
                     rs);
  const cv::Mat front =
      render::render(frame.shapes,
                     render::Camera::front(target, style.elevation_rad, style.px_per_m,
                                           style.view_width_px, style.view_height_px),
                     rs);
  const double scale = text_scale(style);
  const int thick = scale > 0.6 ? 2 : 1;
  const int header = frame_header_px(style);
  cv::Mat out(style.view_height_px + header, 2 * style.view_width_px, CV_8UC3,
              cv::Scalar(255, 255, 255));
  side.copyTo(out(cv::Rect(0, header, style.view_width_px, style.view_height_px)));
  front.copyTo(
      out(cv::Rect(style.view_width_px, header, style.view_width_px, style.view_height_px)));
  cv::line(out, {style.view_width_px, header}, {style.view_width_px, out.rows - 1},
           cv::Scalar(255, 255, 255), 2);

  const int baseline_y = header - 6 - static_cast<int>(std::lround(4 * scale));
  cv::putText(out, "t " + fixed(frame.time_s, 2) + " s   x " + fixed(frame.distance_cm, 1) + " cm",
              {6, baseline_y}, kFont, scale, kText, thick, cv::LINE_AA);
  if (frame.fallen) {
    int b = 0;
    const cv::Size s = cv::getTextSize("FALLEN", kFont, scale, 2, &b);
    cv::putText(out, "FALLEN", {out.cols - s.width - 6, baseline_y}, kFont, scale, kFallen, 2,
                cv::LINE_AA);
  }
  label(out, "side", {6, out.rows - 8}, scale, 1, kText);
  label(out, "front", {style.view_width_px + 6, out.rows - 8}, scale, 1, kText);
  return out;
}

cv::Mat filmstrip(const std::vector<Frame>& frames, const FilmstripOptions& options) {
  if (frames.empty()) throw InputError("filmstrip: no frames to draw");
  std::vector<cv::Mat> images;
  for (const auto& f : frames) images.push_back(frame_image(f, options.frame));
  const int fw = images.front().cols, fh = images.front().rows;
  const int columns = std::clamp(options.columns, 1, static_cast<int>(images.size()));
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  constexpr int kGap = 6;
  int header = 0;
  if (!options.title.empty()) header += 34;
  if (!options.subtitle.empty()) header += 26;
  if (header) header += 6;
  cv::Mat out(header + rows * (fh + kGap) + kGap, columns * (fw + kGap) + kGap, CV_8UC3,
              cv::Scalar(255, 255, 255));
  int y = 0;
  if (!options.title.empty()) {
    y += 28;
    cv::putText(out, options.title, {kGap + 2, y}, kFont, 0.75, kText, 2, cv::LINE_AA);
  }
  if (!options.subtitle.empty()) {
    y += 26;
    cv::putText(out, options.subtitle, {kGap + 2, y}, kFont, 0.55, kText, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    images[i].copyTo(
        out(cv::Rect(kGap + c * (fw + kGap), header + kGap + r * (fh + kGap), fw, fh)));
  }
  return out;
}

void write_filmstrip(const std::filesystem::path& png_path, const std::vector<Frame>& frames,
                     const FilmstripOptions& options) {
  if (png_path.extension() != ".png") {
    throw InputError("cannot write filmstrip to '" + png_path.string() +
                     "': the file name must end in .png");
  }
  write_png_atomic(png_path, filmstrip(frames, options));
}

struct VideoFile::Impl {
  std::filesystem::path path;
  std::filesystem::path tmp;
  cv::Size size;
  cv::VideoWriter writer;
  bool finished = false;
};

VideoFile::VideoFile(const std::filesystem::path& path, double fps, cv::Size frame_size_px)
    : impl_(std::make_unique<Impl>()) {
  if (path.extension() != ".avi") {
    throw InputError("cannot write video to '" + path.string() +
                     "': the file name must end in .avi (Motion-JPEG)");
  }
  if (!(fps > 0.0) || frame_size_px.width < 2 || frame_size_px.height < 2) {
    throw InputError("cannot write video to '" + path.string() + "': bad frame rate or size");
  }
  static std::atomic<unsigned long> counter{0};
  impl_->path = path;
  // The temporary name keeps the .avi extension: OpenCV picks the container by it.
  impl_->tmp =
      path.parent_path() / ("." + path.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                            "-" + std::to_string(counter.fetch_add(1)) + ".avi");
  impl_->size = frame_size_px;
  // FFmpeg's encoder where OpenCV has it (Debian's does); OpenCV's own MJPEG writer otherwise,
  // whose frames some decoders warn about.
  for (const int api : {static_cast<int>(cv::CAP_FFMPEG), static_cast<int>(cv::CAP_OPENCV_MJPEG)}) {
    if (impl_->writer.open(impl_->tmp.string(), api, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                           fps, frame_size_px, true)) {
      break;
    }
  }
  if (!impl_->writer.isOpened()) {
    throw InputError("cannot write video to '" + path.string() +
                     "': OpenCV could not open a Motion-JPEG AVI file there");
  }
}

VideoFile::~VideoFile() {
  if (impl_ && !impl_->finished) {
    impl_->writer.release();
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
  }
}

void VideoFile::add(const cv::Mat& frame) {
  if (frame.size() == impl_->size) {
    impl_->writer.write(frame);
  } else {
    cv::Mat resized;
    cv::resize(frame, resized, impl_->size, 0, 0, cv::INTER_AREA);
    impl_->writer.write(resized);
  }
  ++frames_;
}

void VideoFile::finish() {
  if (impl_->finished) return;
  impl_->writer.release();
  if (frames_ == 0) {
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
    impl_->finished = true;
    throw InputError("video '" + impl_->path.string() + "': no frames were written");
  }
  std::error_code ec;
  std::filesystem::rename(impl_->tmp, impl_->path, ec);
  if (ec) {
    std::filesystem::remove(impl_->tmp, ec);
    impl_->finished = true;
    throw InputError("cannot write video to '" + impl_->path.string() + "': " + ec.message());
  }
  impl_->finished = true;
}

}  // namespace gaitcoach::reports::film
