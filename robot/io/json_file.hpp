#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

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

// A whole number of T's range, or InputError. nlohmann's get<T>() converts a JSON float to an
// integer type with a plain cast, undefined behaviour when the float is outside T's range (a
// seed of 1e26, found by baseline_fuzz; -1.5 for an unsigned seed), and wraps a negative integer
// into an unsigned type: neither is read as some other number.
template <typename T>
T json_whole_number(const nlohmann::json& v, const char* key, const std::string& where) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (std::in_range<T>(u)) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (std::in_range<T>(i)) return static_cast<T>(i);
  } else if (v.is_number_float()) {
    // 1001.0 is 1001; the bounds are T's, exactly representable as doubles.
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::trunc(d) &&
        d >= static_cast<double>(std::numeric_limits<T>::min()) &&
        d < std::ldexp(1.0, std::numeric_limits<T>::digits)) {
      return static_cast<T>(d);
    }
  } else {
    throw InputError(where + ": field \"" + key + "\" has the wrong type");
  }
  throw InputError(where + ": field \"" + key + "\" = " + v.dump() +
                   " is not a whole number from " + std::to_string(std::numeric_limits<T>::min()) +
                   " to " + std::to_string(std::numeric_limits<T>::max()));
}

// The field `key` of the object j as a T (an integer type through json_whole_number). Throws
// InputError "<where>: missing field "key"", "<where>: field "key" has the wrong type" or, for
// an integer out of T's range, names the range.
template <typename T>
T json_field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing field \"" + key + "\"");
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return json_whole_number<T>(j.at(key), key, where);
  } else {
    try {
      return j.at(key).get<T>();
    } catch (const nlohmann::json::exception&) {
      throw InputError(where + ": field \"" + key + "\" has the wrong type");
    }
  }
}

}  // namespace gaitcoach::robot
