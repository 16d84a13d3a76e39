#include "robot/io/json_file.hpp"

#include "robot/error.hpp"
#include "robot/io/text_file.hpp"

namespace gaitcoach::robot {

nlohmann::json parse_json(std::string_view text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON: " + e.what());
  }
}

nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view missing_hint) {
  return parse_json(read_text_file(path, missing_hint), path.string());
}

}  // namespace gaitcoach::robot
