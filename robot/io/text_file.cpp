#include "robot/io/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "robot/error.hpp"

namespace gaitcoach::robot {

std::string read_text_file(const std::filesystem::path& path, std::string_view missing_hint) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) {
    throw InputError(path.string() + ": is a directory, not a file");
  }
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw InputError(path.string() + ": cannot read: " + ec.message());
  }
  if (!std::filesystem::exists(status)) {
    std::string message = path.string() + ": missing";
    if (!missing_hint.empty()) message += " (" + std::string(missing_hint) + ")";
    throw InputError(message);
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() +
                     ": cannot read: " + (errno != 0 ? std::strerror(errno) : "cannot open"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": cannot read: an I/O error");
  return text.str();
}

}  // namespace gaitcoach::robot
