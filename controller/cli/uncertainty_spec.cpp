#include "controller/cli/uncertainty_spec.hpp"
#include "controller/cli/uses.hpp"

#include <stdexcept>

namespace gaitcoach::cli {

const std::vector<std::string>& uncertainty_source_names() {
  static const std::vector<std::string> names{"servo", "sensor_noise", "friction_patches",
                                              "floor", "mass",         "pushes"};
  return names;
}

UncertaintyConfig with_source_scaled(UncertaintyConfig c, const std::string& source, double scale) {
  auto set = [scale](auto& s) {
    s.enabled = true;
    s.scale = scale;
  };
  if (source == "servo") {
    set(c.servo);
  } else if (source == "sensor_noise") {
    set(c.sensor_noise);
  } else if (source == "friction_patches") {
    set(c.friction_patches);
  } else if (source == "floor") {
    set(c.floor);
  } else if (source == "mass") {
    set(c.mass);
  } else if (source == "pushes") {
    set(c.pushes);
  } else {
    throw std::invalid_argument("not an uncertainty source: " + source);
  }
  return c;
}

}  // namespace gaitcoach::cli
