#include "robot/io/json_file.hpp"

#include <fstream>
#include <sstream>

#include "robot/error.hpp"

namespace gaitcoach::robot {

nlohmann::json parse_json(std::string_view text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON: " + e.what());
  }
}

nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view missing_hint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::string message = path.string() + ": missing";
    if (!missing_hint.empty()) message += " (" + std::string(missing_hint) + ")";
    throw InputError(message);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json(text.str(), path.string());
}

}  // namespace gaitcoach::robot
