#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "robot/error.hpp"

namespace gaitcoach::robot {

// Parses a JSON document read from `source` (a path or a description, for the message). Throws
// InputError "<source>: not valid JSON: <the parser's message>".
nlohmann::json parse_json(std::string_view text, const std::string& source);

// Reads and parses a JSON file. Throws InputError "<path>: missing" when it cannot be opened
// (followed by " (<missing_hint>)" when a hint is given, e.g. "not an evaluation directory?"),
// and as parse_json does when it does not parse.
nlohmann::json read_json_file(const std::filesystem::path& path,
                              std::string_view missing_hint = {});

// The field `key` of the object j as a T. Throws InputError "<where>: missing field "key"" or
// "<where>: field "key" has the wrong type".
template <typename T>
T json_field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing field \"" + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(where + ": field \"" + key + "\" has the wrong type");
  }
}

}  // namespace gaitcoach::robot
