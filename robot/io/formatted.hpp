#pragma once

#include <string>

namespace gaitcoach::robot {

// One number as a printf conversion writes it: formatted("%+.1f cm", -3.25) is "-3.2 cm".
// `pattern` holds one conversion of a double; the text is cut at 63 characters.
std::string formatted(const char* pattern, double value);

}  // namespace gaitcoach::robot
