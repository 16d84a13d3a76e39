#include "robot/io/formatted.hpp"

#include <cstdio>

namespace gaitcoach::robot {

std::string formatted(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

}  // namespace gaitcoach::robot
