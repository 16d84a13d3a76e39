#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "reports/uses.hpp"

namespace gaitcoach::reports {

// Encodes `image` (8-bit, 1, 3 or 4 channels) as PNG with cv::imencode and writes it with
// write_file_atomic. Throws InputError on an empty image or one PNG cannot hold.
void write_png_atomic(const std::filesystem::path& path, const cv::Mat& image);

// The PNG bytes write_png_atomic would write, for callers that encode everything before
// writing anything.
std::string encode_png(const cv::Mat& image, const std::filesystem::path& path_for_messages);

}  // namespace gaitcoach::reports
