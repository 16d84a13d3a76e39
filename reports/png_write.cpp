#include "reports/png_write.hpp"

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::reports {
std::string encode_png(const cv::Mat& image, const std::filesystem::path& path_for_messages) {
  const std::string where = "'" + path_for_messages.string() + "'";
  if (image.empty()) throw InputError("cannot write PNG " + where + ": the image is empty");
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw InputError("cannot write PNG " + where + ": the image is not 8- or 16-bit");
  }
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", image, png)) {
      throw InputError("cannot write PNG " + where + ": encoding failed");
    }
  } catch (const cv::Exception& e) {
    throw InputError("cannot write PNG " + where + ": " + e.err);
  }
  return std::string(png.begin(), png.end());
}

void write_png_atomic(const std::filesystem::path& path, const cv::Mat& image) {
  write_file_atomic(path, encode_png(image, path));
}

}  // namespace gaitcoach::reports
