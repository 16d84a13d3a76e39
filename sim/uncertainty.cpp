#include "sim/uncertainty.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <variant>
#include <vector>

#include "robot/error.hpp"
#include "robot/io/json_file.hpp"
#include "robot/io/text_file.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

// One parameter: where it lives in the JSON and in the struct, and its range.
struct Field {
  std::string section;  // empty for top-level keys
  std::string key;
  std::variant<bool*, double*> value;
  double lo = 0.0;
  double hi = 0.0;
  std::string path() const { return section.empty() ? key : section + "." + key; }
};

std::vector<Field> fields(UncertaintyConfig& c) {
  std::vector<Field> f;
  auto source = [&f](const std::string& section, bool& enabled, double& scale) {
    f.push_back({section, "enabled", &enabled, 0, 0});
    f.push_back({section, "scale", &scale, 0.0, 10.0});
  };
  f.push_back({"", "scale", &c.scale, 0.0, 10.0});
  source("servo", c.servo.enabled, c.servo.scale);
  f.push_back({"servo", "offset_sigma_rad", &c.servo.offset_sigma_rad, 0.0, 0.05});
  f.push_back({"servo", "backlash_rad", &c.servo.backlash_rad, 0.0, 0.05});
  f.push_back({"servo", "kp_scatter", &c.servo.kp_scatter, 0.0, 0.5});
  source("sensor_noise", c.sensor_noise.enabled, c.sensor_noise.scale);
  f.push_back({"area", "x_min_m", &c.area.x_min_m, -100.0, 100.0});
  f.push_back({"area", "x_max_m", &c.area.x_max_m, -100.0, 100.0});
  f.push_back({"area", "half_width_m", &c.area.half_width_m, 0.1, 20.0});
  source("friction_patches", c.friction_patches.enabled, c.friction_patches.scale);
  f.push_back({"friction_patches", "patch_m", &c.friction_patches.patch_m, 0.05, 10.0});
  f.push_back({"friction_patches", "variation", &c.friction_patches.variation, 0.0, 0.9});
  source("floor", c.floor.enabled, c.floor.scale);
  f.push_back({"floor", "amplitude_m", &c.floor.amplitude_m, 0.0, 0.02});
  f.push_back({"floor", "correlation_length_m", &c.floor.correlation_length_m, 0.02, 5.0});
  f.push_back({"floor", "grid_m", &c.floor.grid_m, 0.01, 0.5});
  source("mass", c.mass.enabled, c.mass.scale);
  f.push_back({"mass", "mass_fraction", &c.mass.mass_fraction, 0.0, 0.5});
  f.push_back({"mass", "com_offset_m", &c.mass.com_offset_m, 0.0, 0.02});
  source("pushes", c.pushes.enabled, c.pushes.scale);
  f.push_back({"pushes", "mean_interval_s", &c.pushes.mean_interval_s, 0.1, 1.0e6});
  f.push_back({"pushes", "duration_s", &c.pushes.duration_s, 0.001, 5.0});
  f.push_back({"pushes", "force_n", &c.pushes.force_n, 0.0, 100.0});
  return f;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_range(const Field& field, const std::string& where) {
  const double* v =
      std::get_if<double*>(&field.value) ? *std::get_if<double*>(&field.value) : nullptr;
  if (v == nullptr) return;
  if (!std::isfinite(*v) || *v < field.lo || *v > field.hi) {
    throw InputError(where + ": '" + field.path() + "' = " + number_text(*v) +
                     " is out of range [" + number_text(field.lo) + ", " + number_text(field.hi) +
                     "]");
  }
}

// Magnitudes after scaling must still make physical sense.
void check_effective(const UncertaintyConfig& c, const std::string& where) {
  auto refuse = [&where](const std::string& what) { throw InputError(where + ": " + what); };
  if (c.factor(c.servo) * c.servo.kp_scatter >= 1.0) {
    refuse("servo.kp_scatter times the scales reaches 1: a servo could lose its gain");
  }
  if (c.factor(c.friction_patches) * c.friction_patches.variation >= 1.0) {
    refuse(
        "friction_patches.variation times the scales reaches 1: a patch could lose its friction");
  }
  if (c.factor(c.mass) * c.mass.mass_fraction >= 1.0) {
    refuse("mass.mass_fraction times the scales reaches 1: a link could lose its mass");
  }
  if (c.factor(c.floor) * c.floor.amplitude_m > 0.05) {
    refuse("floor.amplitude_m times the scales exceeds 0.05 m: that is not a carpet");
  }
  if (!(c.area.x_min_m < c.area.x_max_m)) refuse("area.x_min_m must be below area.x_max_m");
  if (c.floor.correlation_length_m < c.floor.grid_m) {
    refuse("floor.correlation_length_m must be at least floor.grid_m");
  }
  const double points = ((c.area.x_max_m - c.area.x_min_m) / c.floor.grid_m + 1) *
                        (2 * c.area.half_width_m / c.floor.grid_m + 1);
  if (c.factor(c.floor) > 0 && points > 4.0e6) {
    refuse("the floor area over floor.grid_m needs more than 4 million heightfield points");
  }
}

std::string read_text(const std::string& path) {
  try {
    return read_text_file(path);
  } catch (const InputError& e) {
    // read_text_file says "<path>: <why>"; this sentence names the path once.
    const std::string why = std::string(e.what()).substr(path.size() + 2);
    throw InputError("--uncertainty: cannot read '" + path + "': " + why +
                     " (expected none, default or a JSON file)");
  }
}

// A key from the file as JSON writes it, quoted and escaped: a key holding a line break (JSON's
// "\n") would otherwise split the one-line error (found by uncertainty_fuzz).
std::string quoted_key(const std::string& key) {
  return nlohmann::json(key).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string type_name(const nlohmann::json& j) {
  return j.type_name();
}

constexpr const char* kSensorNoiseKey = "sensor_noise_sigmas";
constexpr const char* kCarpetKey = "carpet";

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
          {"stiffness_npm_per_m2", f.stiffness_npm_per_m2},
          {"damping_nspm_per_m2", f.damping_nspm_per_m2},
          {"sole_area_m2", f.sole_area_m2}};
}

// A read-only section of a shown file must hold the simulation's own values.
void check_read_only(const std::string& spec, const std::string& key, const nlohmann::json& given,
                     const nlohmann::json& actual) {
  if (!given.is_object()) {
    throw InputError(spec + ": '" + key + "' must be an object, not " + given.type_name());
  }
  for (const auto& [name, value] : given.items()) {
    const auto it = actual.find(name);
    if (it == actual.end())
      throw InputError(spec + ": unknown key " + quoted_key(key + "." + name));
    if (!value.is_number() || value != *it) {
      throw InputError(spec + ": '" + key + "." + name + "' is " + value.dump() +
                       " but the simulation's is " + it->dump() + "; '" + key +
                       "' is printed by `gaitcoach uncertainty show` for reading and an "
                       "uncertainty file cannot change it (remove the section)");
    }
  }
}

}  // namespace

void validate_uncertainty(const UncertaintyConfig& config, const std::string& where) {
  UncertaintyConfig copy = config;
  for (const Field& f : fields(copy)) check_range(f, where);
  check_effective(config, where);
}

UncertaintyConfig load_uncertainty(const std::string& spec) {
  if (spec == "default") return UncertaintyConfig::defaults();
  if (spec == "none") return UncertaintyConfig::none();
  const std::string text = read_text(spec);
  const nlohmann::json doc = parse_json(text, spec);
  if (!doc.is_object())
    throw InputError(spec + ": expected a JSON object of uncertainty parameters");

  UncertaintyConfig c = UncertaintyConfig::defaults();
  if (const auto base = doc.find("base"); base != doc.end()) {
    if (!base->is_string() || (*base != "none" && *base != "default")) {
      throw InputError(spec + ": 'base' must be \"none\" or \"default\"");
    }
    if (*base == "none") c = UncertaintyConfig::none();
  }
  std::vector<Field> table = fields(c);
  auto find = [&table](const std::string& section, const std::string& key) -> Field* {
    for (Field& f : table) {
      if (f.section == section && f.key == key) return &f;
    }
    return nullptr;
  };
  auto is_section = [&table](const std::string& name) {
    for (const Field& f : table) {
      if (f.section == name) return true;
    }
    return false;
  };
  auto assign = [&spec](Field& f, const nlohmann::json& v) {
    if (std::holds_alternative<bool*>(f.value)) {
      if (!v.is_boolean()) {
        throw InputError(spec + ": '" + f.path() + "' must be true or false, not " + type_name(v));
      }
      *std::get<bool*>(f.value) = v.get<bool>();
    } else {
      if (!v.is_number()) {
        throw InputError(spec + ": '" + f.path() + "' must be a number, not " + type_name(v));
      }
      *std::get<double*>(f.value) = v.get<double>();
      check_range(f, spec);
    }
  };
  const SimConfig simulation;
  for (const auto& [key, value] : doc.items()) {
    if (key == "base") continue;
    if (key == kSensorNoiseKey) {
      check_read_only(spec, key, value, sensor_noise_json(simulation.noise));
      continue;
    }
    if (key == kCarpetKey) {
      check_read_only(spec, key, value, carpet_json(simulation.floor));
      continue;
    }
    if (Field* f = find("", key)) {
      assign(*f, value);
      continue;
    }
    if (!is_section(key)) throw InputError(spec + ": unknown key " + quoted_key(key));
    if (!value.is_object()) {
      throw InputError(spec + ": '" + key + "' must be an object of parameters, not " +
                       type_name(value));
    }
    for (const auto& [inner, v] : value.items()) {
      Field* f = find(key, inner);
      if (f == nullptr) throw InputError(spec + ": unknown key " + quoted_key(key + "." + inner));
      assign(*f, v);
    }
  }
  validate_uncertainty(c, spec);
  return c;
}

std::string uncertainty_json(const UncertaintyConfig& config) {
  UncertaintyConfig copy = config;
  nlohmann::ordered_json j;
  for (const Field& f : fields(copy)) {
    nlohmann::ordered_json& slot = f.section.empty() ? j[f.key] : j[f.section][f.key];
    if (std::holds_alternative<bool*>(f.value)) {
      slot = *std::get<bool*>(f.value);
    } else {
      slot = *std::get<double*>(f.value);
    }
  }
  return j.dump(2);
}

std::string uncertainty_show_json(const UncertaintyConfig& config, const SimConfig& simulation) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(uncertainty_json(config));
  j[kSensorNoiseKey] = sensor_noise_json(simulation.noise);
  j[kCarpetKey] = carpet_json(simulation.floor);
  return j.dump(2);
}

}  // namespace gaitcoach::sim
