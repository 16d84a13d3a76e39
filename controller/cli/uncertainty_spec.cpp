#include "controller/cli/uncertainty_spec.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "robot/error.hpp"
#include "sim/uncertainty.hpp"

namespace gaitcoach::cli {
namespace {

const char* const kSensorNoiseKey = "sensor_noise_sigmas";
const char* const kCarpetKey = "carpet";

nlohmann::ordered_json sensor_noise_json(const SensorNoiseConfig& n) {
  return {{"accelerometer_sigma_mps2", n.accelerometer_sigma_mps2},
          {"accelerometer_bias_sigma_mps2", n.accelerometer_bias_sigma_mps2},
          {"gyroscope_sigma_radps", n.gyroscope_sigma_radps},
          {"gyroscope_bias_sigma_radps", n.gyroscope_bias_sigma_radps},
          {"angle_sigma_rad", n.angle_sigma_rad},
          {"angle_bias_sigma_rad", n.angle_bias_sigma_rad},
          {"fsr_sigma_kg", n.fsr_sigma_kg},
          {"encoder_bits", n.encoder_bits}};
}

nlohmann::ordered_json carpet_json(const FloorConfig& f) {
  return {{"friction", f.friction},
          {"rolling_friction", f.rolling_friction},
          {"spinning_friction", f.spinning_friction},
          {"contact_stiffness_npm", f.contact_stiffness_npm},
          {"contact_damping_nspm", f.contact_damping_nspm}};
}

// A temporary file holding `text`, removed when this goes out of scope.
class TempJson {
 public:
  explicit TempJson(const std::string& text) {
    std::string name =
        (std::filesystem::temp_directory_path() / "gaitcoach-uncertainty-XXXXXX").string();
    const int fd = mkstemp(name.data());
    if (fd < 0) throw std::runtime_error("cannot create a temporary file for " + name);
    close(fd);
    path_ = name;
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~TempJson() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TempJson(const TempJson&) = delete;
  TempJson& operator=(const TempJson&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Checks one read-only section of a shown file against the simulator's values.
void check_fixed_section(const std::string& spec, const std::string& key,
                         const nlohmann::json& given, const nlohmann::json& actual) {
  if (!given.is_object()) {
    throw InputError(spec + ": '" + key + "' must be an object, not " + given.type_name());
  }
  for (const auto& [name, value] : given.items()) {
    const auto it = actual.find(name);
    if (it == actual.end()) throw InputError(spec + ": unknown key '" + key + "." + name + "'");
    if (!value.is_number() || value != *it) {
      throw InputError(spec + ": '" + key + "." + name + "' is " + value.dump() +
                       " but the simulator's is " + it->dump() + "; `gaitcoach uncertainty show` " +
                       "prints '" + key + "' for information, and an uncertainty file cannot " +
                       "change it (remove the section)");
    }
  }
}

}  // namespace

nlohmann::ordered_json uncertainty_show_json(const UncertaintyConfig& config,
                                             const SimConfig& simulation) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(uncertainty_json(config));
  j[kSensorNoiseKey] = sensor_noise_json(simulation.noise);
  j[kCarpetKey] = carpet_json(simulation.floor);
  return j;
}

UncertaintyConfig load_uncertainty_spec(const std::string& spec) {
  if (spec == "none" || spec == "default") return load_uncertainty(spec);
  std::ifstream in(spec, std::ios::binary);
  if (!in) return load_uncertainty(spec);  // its message for a file it cannot read
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error&) {
    return load_uncertainty(spec);  // its message for a file that is not JSON
  }
  if (!doc.is_object() || (!doc.contains(kSensorNoiseKey) && !doc.contains(kCarpetKey))) {
    return load_uncertainty(spec);
  }
  const SimConfig simulation;
  if (doc.contains(kSensorNoiseKey)) {
    check_fixed_section(spec, kSensorNoiseKey, doc[kSensorNoiseKey],
                        sensor_noise_json(simulation.noise));
    doc.erase(kSensorNoiseKey);
  }
  if (doc.contains(kCarpetKey)) {
    check_fixed_section(spec, kCarpetKey, doc[kCarpetKey], carpet_json(simulation.floor));
    doc.erase(kCarpetKey);
  }
  // load_uncertainty reads a file: the rest goes through a temporary one, and its messages name
  // the user's file.
  const TempJson rest(doc.dump());
  try {
    return load_uncertainty(rest.path());
  } catch (const InputError& e) {
    std::string message = e.what();
    for (auto at = message.find(rest.path()); at != std::string::npos;
         at = message.find(rest.path(), at + spec.size())) {
      message.replace(at, rest.path().size(), spec);
    }
    throw InputError(message);
  }
}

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
