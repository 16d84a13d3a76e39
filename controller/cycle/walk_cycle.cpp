#include "controller/cycle/walk_cycle.hpp"

#include <cmath>
#include <fstream>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {

namespace {

// What a loaded cycle may hold: a joint angle within a full turn, a reading within what any of
// the Nao's sensors can report (m/s^2, rad/s, rad, kg), a control period of at most a second.
// Beyond them a file is corrupt, and a simulation fed with it would fail far from the cause.
constexpr double kMaxJointAngleRad = 6.283185307179586;
constexpr double kMaxSensorValue = 1.0e4;
constexpr double kMaxTimestepS = 1.0;

}  // namespace

const JointArray<double>& WalkCycle::at(int t) const {
  const int n = T();
  return commands[static_cast<std::size_t>(((t % n) + n) % n)];
}

std::string cycle_joint_column(Joint j) {
  return std::string(joint_name(j)) + "_rad";
}

namespace {

void write_sensor_model(const std::filesystem::path& file, const SensorModel& model) {
  CsvTable sensors;
  sensors.columns.push_back("t");
  for (const auto& name : sensor_channel_names()) sensors.columns.push_back("mean_" + name);
  for (const auto& name : sensor_channel_names()) sensors.columns.push_back("sigma_" + name);
  for (int t = 0; t < model.T(); ++t) {
    std::vector<double> row{static_cast<double>(t)};
    for (double v : model.mean[static_cast<std::size_t>(t)]) row.push_back(v);
    for (double v : model.sigma[static_cast<std::size_t>(t)]) row.push_back(v);
    sensors.rows.push_back(std::move(row));
  }
  write_csv(file, sensors);
}

SensorModel read_sensor_model(const std::filesystem::path& file, int T) {
  const CsvTable sensors = read_csv(file);
  if (static_cast<int>(sensors.rows.size()) != T) {
    throw InputError(file.string() + ": " + std::to_string(sensors.rows.size()) +
                     " rows, cycle.json says T = " + std::to_string(T) + " (truncated file?)");
  }
  std::vector<std::size_t> mean_cols, sigma_cols;
  std::vector<std::string> known{"t"};
  for (const auto& name : sensor_channel_names()) {
    mean_cols.push_back(sensors.column("mean_" + name));
    sigma_cols.push_back(sensors.column("sigma_" + name));
    known.push_back("mean_" + name);
    known.push_back("sigma_" + name);
  }
  sensors.expect_only_columns(known);
  SensorModel model;
  for (int t = 0; t < T; ++t) {
    std::array<double, kSensorChannelCount> m{}, s{};
    for (std::size_t k = 0; k < mean_cols.size(); ++k) {
      m[k] = sensors.rows[static_cast<std::size_t>(t)][mean_cols[k]];
      s[k] = sensors.rows[static_cast<std::size_t>(t)][sigma_cols[k]];
      if (s[k] < 0) {
        throw InputError(file.string() + ":" + std::to_string(t + 2) + ": sigma of " +
                         sensor_channel_names()[k] + " is negative");
      }
      if (std::abs(m[k]) > kMaxSensorValue || s[k] > kMaxSensorValue) {
        throw InputError(
            file.string() + ":" + std::to_string(t + 2) + ": " + sensor_channel_names()[k] + ": " +
            format_number(std::abs(m[k]) > kMaxSensorValue ? m[k] : s[k]) +
            " is beyond any sensor's range (at most " + format_number(kMaxSensorValue) + ")");
      }
    }
    model.mean.push_back(m);
    model.sigma.push_back(s);
  }
  return model;
}

constexpr const char* kSmoothedFile = "smoothed_sensor_model.csv";
constexpr const char* kRefittedFile = "refitted_sensor_model.csv";

std::string windowed_file(const std::string& stem, int window) {
  return stem + "_w" + std::to_string(window) + ".csv";
}

void check_models(const std::filesystem::path& dir, const std::vector<SmoothedSensorModel>& models,
                  int T) {
  for (const auto& m : models) {
    if (m.model.T() != T) {
      throw InputError(dir.string() +
                       ": a smoothed sensor model and the walk cycle differ in length");
    }
    if (m.window < 1) {
      throw InputError(dir.string() + ": a smoothed sensor model's window must be at least 1");
    }
  }
}

// {"file", "window"} entries of `key` in cycle.json, each model read from its file.
std::vector<SmoothedSensorModel> read_windowed(const std::filesystem::path& dir,
                                               const nlohmann::json& list, const std::string& what,
                                               int T) {
  std::vector<SmoothedSensorModel> out;
  if (!list.is_array()) throw InputError(what + " must be a list of {file, window}");
  for (const auto& m : list) {
    if (!m.is_object() || !m.contains("file") || !m["file"].is_string() || !m.contains("window")) {
      throw InputError(what + ": an entry needs a string file and a window, got " + m.dump());
    }
    const std::string file = m["file"].get<std::string>();
    if (file.empty() || file.find('/') != std::string::npos) {
      throw InputError(what + ": '" + file + "' is not a file name in the cycle directory");
    }
    out.push_back(
        {smoothing_window_value(m["window"], what + ".window"), read_sensor_model(dir / file, T)});
  }
  return out;
}

}  // namespace

const SensorModel* CycleDirectory::smoothed_model(int window, bool refitted) const {
  const auto& others = refitted ? refitted_smoothed : other_smoothed;
  if (!refitted && smoothed && smoothed->window == window) return &smoothed->model;
  for (const auto& m : others) {
    if (m.window == window) return &m.model;
  }
  return nullptr;
}

void save_cycle_directory(const std::filesystem::path& dir, const CycleDirectory& c) {
  if (c.cycle.T() == 0) throw InputError(dir.string() + ": refusing to write an empty walk cycle");
  if (c.sensors.T() != c.cycle.T() || (c.smoothed && c.smoothed->model.T() != c.cycle.T())) {
    throw InputError(dir.string() + ": the sensor model and the walk cycle differ in length");
  }
  if (c.smoothed && c.smoothed->window < 1) {
    throw InputError(dir.string() + ": the smoothed sensor model's window must be at least 1");
  }
  check_models(dir, c.other_smoothed, c.cycle.T());
  check_models(dir, c.refitted_smoothed, c.cycle.T());
  if (c.refitted_sensors && c.refitted_sensors->T() != c.cycle.T()) {
    throw InputError(dir.string() +
                     ": the refitted sensor model and the walk cycle differ in length");
  }
  const std::filesystem::path tmp = dir.string() + ".tmp";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);

  CsvTable cycle;
  cycle.columns.push_back("t");
  for (const auto& info : joint_table()) cycle.columns.push_back(cycle_joint_column(info.joint));
  for (int t = 0; t < c.cycle.T(); ++t) {
    std::vector<double> row{static_cast<double>(t)};
    for (const auto& info : joint_table()) row.push_back(c.cycle.at(t)[info.joint]);
    cycle.rows.push_back(std::move(row));
  }
  write_csv(tmp / "walk_cycle.csv", cycle);

  write_sensor_model(tmp / "sensor_model.csv", c.sensors);

  nlohmann::ordered_json info = c.info;
  info.erase("smoothed_sensor_model");
  info.erase("smoothed_sensor_models");
  info.erase("refitted_sensor_models");
  if (c.smoothed) {
    write_sensor_model(tmp / kSmoothedFile, c.smoothed->model);
    info["smoothed_sensor_model"] = {{"file", kSmoothedFile}, {"window", c.smoothed->window}};
  }
  const auto write_windowed = [&](const std::vector<SmoothedSensorModel>& models,
                                  const std::string& stem) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const auto& m : models) {
      const std::string file = windowed_file(stem, m.window);
      write_sensor_model(tmp / file, m.model);
      list.push_back({{"file", file}, {"window", m.window}});
    }
    return list;
  };
  if (!c.other_smoothed.empty()) {
    info["smoothed_sensor_models"] = write_windowed(c.other_smoothed, "smoothed_sensor_model");
  }
  if (c.refitted_sensors) {
    write_sensor_model(tmp / kRefittedFile, *c.refitted_sensors);
    info["refitted_sensor_models"] = {
        {"file", kRefittedFile},
        {"smoothed", write_windowed(c.refitted_smoothed, "refitted_smoothed_sensor_model")}};
  }
  info["T"] = c.cycle.T();
  info["timestep_s"] = c.cycle.timestep_s;
  write_file_atomic(tmp / "cycle.json", info.dump(2) + "\n");

  const std::filesystem::path old = dir.string() + ".old";
  std::filesystem::remove_all(old);
  if (std::filesystem::exists(dir)) std::filesystem::rename(dir, old);
  std::filesystem::rename(tmp, dir);
  std::filesystem::remove_all(old);
}

CycleDirectory load_cycle_directory(const std::filesystem::path& dir) {
  if (std::error_code ignored; !std::filesystem::is_directory(dir, ignored)) {
    throw InputError(dir.string() + ": not a cycle directory (missing folder)");
  }
  CycleDirectory c;
  const auto info_path = dir / "cycle.json";
  c.info = read_json_file(info_path);
  if (!c.info.is_object() || !c.info.contains("T") || !c.info["T"].is_number_integer() ||
      !c.info.contains("timestep_s") || !c.info["timestep_s"].is_number()) {
    throw InputError(info_path.string() + ": needs integer T and number timestep_s");
  }
  const int T = json_whole_number<int>(c.info["T"], "T", info_path.string());
  c.cycle.timestep_s = c.info["timestep_s"].get<double>();
  if (T <= 0 || !(c.cycle.timestep_s > 0)) {
    throw InputError(info_path.string() + ": T and timestep_s must be positive");
  }
  if (!(c.cycle.timestep_s <= kMaxTimestepS)) {
    throw InputError(info_path.string() + ": timestep_s = " + format_number(c.cycle.timestep_s) +
                     " s is not a control period (at most " + format_number(kMaxTimestepS) + " s)");
  }

  const CsvTable cycle = read_csv(dir / "walk_cycle.csv");
  if (static_cast<int>(cycle.rows.size()) != T) {
    throw InputError((dir / "walk_cycle.csv").string() + ": " + std::to_string(cycle.rows.size()) +
                     " rows, cycle.json says T = " + std::to_string(T) + " (truncated file?)");
  }
  std::vector<std::size_t> columns;
  std::vector<std::string> known{"t"};
  for (const auto& info : joint_table()) {
    columns.push_back(cycle.column(cycle_joint_column(info.joint)));
    known.push_back(cycle_joint_column(info.joint));
  }
  cycle.expect_only_columns(known);
  for (int t = 0; t < T; ++t) {
    JointArray<double> q{};
    for (std::size_t j = 0; j < columns.size(); ++j) {
      q[j] = cycle.rows[static_cast<std::size_t>(t)][columns[j]];
      if (std::abs(q[j]) > kMaxJointAngleRad) {
        throw InputError((dir / "walk_cycle.csv").string() + ":" + std::to_string(t + 2) +
                         ": column '" + cycle.columns[columns[j]] + "': " + format_number(q[j]) +
                         " rad is beyond a full turn, not a joint angle");
      }
    }
    c.cycle.commands.push_back(q);
  }

  c.sensors = read_sensor_model(dir / "sensor_model.csv", T);
  if (c.info.contains("smoothed_sensor_model")) {
    const auto& m = c.info["smoothed_sensor_model"];
    if (!m.is_object() || !m.contains("window")) {
      throw InputError(info_path.string() + ": smoothed_sensor_model needs a window, got " +
                       m.dump());
    }
    c.smoothed = SmoothedSensorModel{
        smoothing_window_value(m["window"], info_path.string() + ": smoothed_sensor_model.window"),
        read_sensor_model(dir / kSmoothedFile, T)};
  }
  if (c.info.contains("smoothed_sensor_models")) {
    c.other_smoothed = read_windowed(dir, c.info["smoothed_sensor_models"],
                                     info_path.string() + ": smoothed_sensor_models", T);
  }
  if (c.info.contains("refitted_sensor_models")) {
    const auto& r = c.info["refitted_sensor_models"];
    const std::string what = info_path.string() + ": refitted_sensor_models";
    if (!r.is_object() || r.value("file", std::string()) != kRefittedFile) {
      throw InputError(what + " needs {\"file\": \"" + kRefittedFile + "\", \"smoothed\": [...]}");
    }
    c.refitted_sensors = read_sensor_model(dir / kRefittedFile, T);
    if (r.contains("smoothed")) c.refitted_smoothed = read_windowed(dir, r["smoothed"], what, T);
  }
  return c;
}

}  // namespace gaitcoach::controller
