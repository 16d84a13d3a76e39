#include "controller/demonstration/demonstration_set.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <utility>

#include "controller/cycle/sensor_smoother.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/csv_table.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

const std::vector<std::string>& demo_columns() {
  static const std::vector<std::string> c{"t",         "acc_x_mps2", "acc_y_mps2",    "left_x_mm",
                                          "left_y_mm", "right_x_mm", "right_y_mm",    "session",
                                          "run",       "time_s",     "time_to_fall_s"};
  return c;
}

const std::vector<std::string>& joint_demo_columns() {
  static const std::vector<std::string> c{"t",
                                          "acc_x_mps2",
                                          "acc_y_mps2",
                                          "left_hip_roll_rad",
                                          "left_hip_pitch_rad",
                                          "right_hip_roll_rad",
                                          "right_hip_pitch_rad",
                                          "session",
                                          "run",
                                          "time_s",
                                          "time_to_fall_s"};
  return c;
}

// Reads the named columns of a table, checking every cell: one sentence naming the file, the
// line and the column for anything wrong.
class CheckedTable {
 public:
  // `names` must all be there; `optional` ones may be (columns added in a later version).
  CheckedTable(const std::filesystem::path& path, const std::vector<std::string>& names,
               const std::vector<std::string>& optional = {})
      : path_(path), table_(read_csv(path, /*allow_non_finite=*/true)) {
    for (const auto& n : names) index_[n] = table_.column(n);
    std::vector<std::string> known = names;
    known.insert(known.end(), optional.begin(), optional.end());
    table_.expect_only_columns(known);
  }
  std::size_t rows() const { return table_.rows.size(); }
  // A column files of an older version do not have: NaN there.
  double optional_cell(std::size_t row, const std::string& name) const {
    const auto c = table_.find_column(name);
    return c ? table_.rows[row].at(*c) : NAN;
  }

  double finite(std::size_t row, const std::string& name) const {
    const double v = cell(row, name);
    if (!std::isfinite(v)) fail(row, name, "'" + format_number(v) + "' is not a finite number");
    return v;
  }
  // A finite number of at most `limit` in magnitude: beyond it the file is corrupt.
  double bounded(std::size_t row, const std::string& name, double limit, const char* unit) const {
    const double v = finite(row, name);
    if (std::abs(v) > limit) {
      fail(row, name,
           format_number(v) + " " + unit + " is out of range (at most " + format_number(limit) +
               " " + unit + " either way)");
    }
    return v;
  }
  double non_negative(std::size_t row, const std::string& name) const {
    const double v = finite(row, name);
    if (v < 0) fail(row, name, format_number(v) + " is negative");
    return v;
  }
  // A whole number in [0, limit) (limit 0: no upper bound).
  int index(std::size_t row, const std::string& name, int limit = 0) const {
    const double v = finite(row, name);
    if (v < 0 || v != std::floor(v) || v > 2147483647.0) {
      fail(row, name, format_number(v) + " is not a non-negative whole number");
    }
    if (limit > 0 && v >= limit) {
      fail(row, name,
           format_number(v) + " is outside the walk cycle [0, " + std::to_string(limit) + ")");
    }
    return static_cast<int>(v);
  }
  double cell(std::size_t row, const std::string& name) const {
    return table_.rows[row].at(index_.at(name));
  }
  [[noreturn]] void fail(std::size_t row, const std::string& name, const std::string& what) const {
    // read_csv skips blank lines; the header is line 1, so data row r is line r + 2 when the
    // file has none.
    throw InputError(path_.string() + ":" + std::to_string(row + 2) + ": column '" + name +
                     "': " + what);
  }

 private:
  std::filesystem::path path_;
  CsvTable table_;
  std::map<std::string, std::size_t> index_;
};

// The ranges a demonstration's values can have: an accelerometer reading, a foot displaced by
// at most a metre, a hip offset within a full turn.
double acc(const CheckedTable& t, std::size_t row, const std::string& name) {
  return t.bounded(row, name, 1.0e4, "m/s^2");
}
double foot(const CheckedTable& t, std::size_t row, const std::string& name) {
  return t.bounded(row, name, 1000.0, "mm");
}
double hip(const CheckedTable& t, std::size_t row, const std::string& name) {
  return t.bounded(row, name, 6.283185307179586, "rad");
}

double deviation(const Demonstration& d, const SensorModel& model, double sigma_floor) {
  const auto& mu = model.mean[static_cast<std::size_t>(d.t)];
  const auto& sigma = model.sigma[static_cast<std::size_t>(d.t)];
  double sum = 0.0;
  for (int k = 0; k < 2; ++k) {
    const int ch = k == 0 ? kAccX : kAccY;
    const double z = (d.sensors[static_cast<std::size_t>(k)] - mu[static_cast<std::size_t>(ch)]) /
                     std::max(sigma[static_cast<std::size_t>(ch)], sigma_floor);
    sum += z * z;
  }
  return std::sqrt(sum);
}

}  // namespace

double median_correction_speed_mm_per_s(const DemonstrationSet& set) {
  std::vector<double> speeds;
  for (std::size_t i = 0; i + 1 < set.points.size(); ++i) {
    const Demonstration& a = set.points[i];
    const Demonstration& b = set.points[i + 1];
    const double dt = b.time_s - a.time_s;
    if (a.session != b.session || a.run != b.run || !(dt > 0)) continue;
    const auto ca = a.correction.as_array(), cb = b.correction.as_array();
    for (std::size_t k = 0; k < ca.size(); ++k) {
      if (cb[k] != ca[k]) speeds.push_back(std::abs(cb[k] - ca[k]) / dt);
    }
  }
  if (speeds.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = speeds.size();
  std::nth_element(speeds.begin(), speeds.begin() + n / 2, speeds.end());
  const double upper = speeds[n / 2];
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(speeds.begin(), speeds.begin() + n / 2);
  return 0.5 * (lower + upper);
}

void mark_fall(DemonstrationSet& set, int session, int run, double fall_time_s) {
  for (auto& d : set.points) {
    if (d.session == session && d.run == run)
      d.time_to_fall_s = std::max(0.0, fall_time_s - d.time_s);
  }
}

void write_demonstrations_csv(const std::filesystem::path& path, const DemonstrationSet& set) {
  CsvTable table;
  table.columns = demo_columns();
  table.columns.insert(table.columns.end(), {"acc_x_raw_mps2", "acc_y_raw_mps2"});
  table.rows.reserve(set.size());
  for (const auto& d : set.points) {
    const auto& c = d.correction;
    table.rows.push_back({static_cast<double>(d.t), d.sensors[0], d.sensors[1], c.left_x_mm,
                          c.left_y_mm, c.right_x_mm, c.right_y_mm, static_cast<double>(d.session),
                          static_cast<double>(d.run), d.time_s, d.time_to_fall_s, d.raw[0],
                          d.raw[1]});
  }
  write_csv(path, table);
}

namespace {

constexpr const char* kRawX = "acc_x_raw_mps2";
constexpr const char* kRawY = "acc_y_raw_mps2";

// The columns both tables share, after t, S and C.
template <typename Point>
void read_provenance(const CheckedTable& table, std::size_t r, Point& d) {
  d.raw = {table.optional_cell(r, kRawX), table.optional_cell(r, kRawY)};
  d.session = table.index(r, "session");
  d.run = table.index(r, "run");
  d.time_s = table.non_negative(r, "time_s");
  const double fall = table.cell(r, "time_to_fall_s");
  if (std::isnan(fall) || fall < 0) {
    table.fail(
        r, "time_to_fall_s",
        "'" + format_number(fall) + "' is not a non-negative time (inf: the run did not fall)");
  }
  d.time_to_fall_s = fall;
}

}  // namespace

DemonstrationSet read_demonstrations_csv(const std::filesystem::path& path, int T) {
  const CheckedTable table(path, demo_columns(), {kRawX, kRawY});
  DemonstrationSet set;
  set.points.reserve(table.rows());
  for (std::size_t r = 0; r < table.rows(); ++r) {
    Demonstration d;
    d.t = table.index(r, "t", T);
    d.sensors = {acc(table, r, "acc_x_mps2"), acc(table, r, "acc_y_mps2")};
    d.correction = {foot(table, r, "left_x_mm"), foot(table, r, "left_y_mm"),
                    foot(table, r, "right_x_mm"), foot(table, r, "right_y_mm")};
    read_provenance(table, r, d);
    set.points.push_back(d);
  }
  return set;
}

namespace {

template <typename Point>
std::vector<Point> resmoothed_points(const std::vector<Point>& points, int window) {
  if (window < 1) throw InputError("re-smoothing: the window must be at least 1 control cycle");
  std::map<std::pair<int, int>, std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!std::isfinite(points[i].raw[0]) || !std::isfinite(points[i].raw[1])) {
      throw InputError("re-smoothing: demonstration " + std::to_string(i) +
                       " has no raw accelerometer reading (recorded before they were kept; "
                       "record the demonstrations again to smooth them over another window)");
    }
    runs[{points[i].session, points[i].run}].push_back(i);
  }
  std::vector<Point> out = points;
  for (auto& [key, idx] : runs) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return points[a].time_s < points[b].time_s;
    });
    SensorSmoother smoother(window);
    for (std::size_t i : idx) {
      std::array<double, kSensorChannelCount> reading{};
      reading[kAccX] = points[i].raw[0];
      reading[kAccY] = points[i].raw[1];
      const auto& mean = smoother.add(reading);
      out[i].sensors = {mean[kAccX], mean[kAccY]};
    }
  }
  return out;
}

}  // namespace

DemonstrationSet resmoothed(const DemonstrationSet& set, int window) {
  DemonstrationSet out;
  out.points = resmoothed_points(set.points, window);
  return out;
}

std::vector<HipDemonstration> resmoothed(const std::vector<HipDemonstration>& points, int window) {
  return resmoothed_points(points, window);
}

void write_joint_demonstrations_csv(const std::filesystem::path& path,
                                    const std::vector<HipDemonstration>& points) {
  CsvTable table;
  table.columns = joint_demo_columns();
  table.columns.insert(table.columns.end(), {"acc_x_raw_mps2", "acc_y_raw_mps2"});
  table.rows.reserve(points.size());
  for (const auto& d : points) {
    const auto& c = d.correction;
    table.rows.push_back({static_cast<double>(d.t), d.sensors[0], d.sensors[1], c.left_roll_rad,
                          c.left_pitch_rad, c.right_roll_rad, c.right_pitch_rad,
                          static_cast<double>(d.session), static_cast<double>(d.run), d.time_s,
                          d.time_to_fall_s, d.raw[0], d.raw[1]});
  }
  write_csv(path, table);
}

std::vector<HipDemonstration> read_joint_demonstrations_csv(const std::filesystem::path& path,
                                                            int T) {
  const CheckedTable table(path, joint_demo_columns(), {kRawX, kRawY});
  std::vector<HipDemonstration> out;
  out.reserve(table.rows());
  for (std::size_t r = 0; r < table.rows(); ++r) {
    HipDemonstration d;
    d.t = table.index(r, "t", T);
    d.sensors = {acc(table, r, "acc_x_mps2"), acc(table, r, "acc_y_mps2")};
    d.correction = {hip(table, r, "left_hip_roll_rad"), hip(table, r, "left_hip_pitch_rad"),
                    hip(table, r, "right_hip_roll_rad"), hip(table, r, "right_hip_pitch_rad")};
    read_provenance(table, r, d);
    out.push_back(d);
  }
  return out;
}

std::string to_string(DemoInterface interface) {
  return interface == DemoInterface::kJoints ? "joints" : "feet";
}

namespace {

template <typename Point>
void count_runs(const std::vector<Point>& points, nlohmann::ordered_json& info) {
  std::set<int> sessions;
  std::set<std::pair<int, int>> runs, falls;
  for (const auto& d : points) {
    sessions.insert(d.session);
    runs.insert({d.session, d.run});
    if (std::isfinite(d.time_to_fall_s)) falls.insert({d.session, d.run});
  }
  info["points"] = points.size();
  info["sessions"] = sessions.size();
  info["runs"] = runs.size();
  info["falls"] = falls.size();
}

const char* points_file(DemoInterface interface) {
  return interface == DemoInterface::kJoints ? "joint_demonstrations.csv" : "demonstrations.csv";
}

}  // namespace

void save_demo_directory(const std::filesystem::path& dir, const DemoDirectory& demo) {
  const std::filesystem::path tmp = dir.string() + ".tmp";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  nlohmann::ordered_json info = nlohmann::ordered_json::object();
  info["cycle_dir"] = demo.cycle_dir.string();
  info["interface"] = to_string(demo.interface);
  if (demo.interface == DemoInterface::kJoints) {
    write_joint_demonstrations_csv(tmp / points_file(demo.interface), demo.joint_demonstrations);
    count_runs(demo.joint_demonstrations, info);
  } else {
    write_demonstrations_csv(tmp / points_file(demo.interface), demo.demonstrations);
    count_runs(demo.demonstrations.points, info);
  }
  for (const auto& [key, value] : demo.info.items()) {
    if (!info.contains(key)) info[key] = value;
  }
  write_file_atomic(tmp / "demo.json", info.dump(2) + "\n");

  const std::filesystem::path old = dir.string() + ".old";
  std::filesystem::remove_all(old);
  if (std::filesystem::exists(dir)) std::filesystem::rename(dir, old);
  std::filesystem::rename(tmp, dir);
  std::filesystem::remove_all(old);
}

int demonstration_smoothing_window(const DemoDirectory& demo, const std::filesystem::path& dir) {
  return smoothing_window_field(demo.info, (dir / "demo.json").string());
}

DemoDirectory load_demo_directory(const std::filesystem::path& dir) {
  if (std::error_code ignored; !std::filesystem::is_directory(dir, ignored)) {
    throw InputError(dir.string() + ": not a demonstration directory (missing folder)");
  }
  DemoDirectory demo;
  const auto info_path = dir / "demo.json";
  demo.info = read_json_file(info_path);
  if (!demo.info.is_object() || !demo.info.contains("cycle_dir") ||
      !demo.info["cycle_dir"].is_string()) {
    throw InputError(info_path.string() + ": needs a string \"cycle_dir\" (the cycle directory)");
  }
  demo.cycle_dir = demo.info["cycle_dir"].get<std::string>();
  if (demo.info.contains("interface")) {
    const auto& i = demo.info["interface"];
    if (i == "joints") {
      demo.interface = DemoInterface::kJoints;
    } else if (i != "feet") {
      throw InputError(info_path.string() + ": \"interface\" is " + i.dump() +
                       " (expected \"feet\" or \"joints\")");
    }
  }
  const auto points_path = dir / points_file(demo.interface);
  std::size_t rows = 0;
  if (demo.interface == DemoInterface::kJoints) {
    demo.joint_demonstrations = read_joint_demonstrations_csv(points_path);
    rows = demo.joint_demonstrations.size();
  } else {
    demo.demonstrations = read_demonstrations_csv(points_path);
    rows = demo.demonstrations.size();
  }
  if (demo.info.contains("points")) {
    const auto& p = demo.info["points"];
    if (!p.is_number_unsigned() || p.get<std::size_t>() != rows) {
      throw InputError(info_path.string() + ": \"points\" is " + p.dump() + " but " +
                       points_path.string() + " has " + std::to_string(rows) +
                       " rows (truncated file?)");
    }
  }
  return demo;
}

std::filesystem::path resolved_cycle_dir(const std::filesystem::path& demo_dir,
                                         const DemoDirectory& demo) {
  return demo.cycle_dir.is_absolute() ? demo.cycle_dir : demo_dir / demo.cycle_dir;
}

std::string to_string(SelectionRule rule) {
  return rule == SelectionRule::kPoints ? "points" : "cycles";
}

SelectionRule selection_rule_from_string(const std::string& word) {
  if (word == "cycles") return SelectionRule::kCycles;
  if (word == "points") return SelectionRule::kPoints;
  throw InputError("selection: the rule must be cycles or points, not '" + word + "'");
}

nlohmann::json SelectionReport::to_json() const {
  nlohmann::ordered_json j;
  j["rule"] = rule;
  j["total"] = total;
  j["kept"] = kept;
  if (rule == "cycles") {
    j["cycles"] = cycles;
    j["cycles_kept"] = cycles_kept;
  }
  j["dropped"] = {{"zero_correction", zero_correction},
                  {"near_mean", near_mean},
                  {"before_fall", before_fall},
                  {"unjudged", unjudged},
                  {"no_recovery", no_recovery}};
  return j;
}

nlohmann::json to_json(const SelectionOptions& o) {
  nlohmann::ordered_json j;
  j["rule"] = to_string(o.rule);
  j["horizon_cycles"] = o.horizon_cycles;
  j["min_recovery"] = o.min_recovery;
  j["min_deviation_sigma"] = o.min_deviation_sigma;
  j["no_fall_s"] = o.no_fall_s;
  j["sigma_floor"] = o.sigma_floor;
  j["keep_zero_corrections"] = o.keep_zero_corrections;
  return j;
}

SelectionOptions selection_options_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": the selection options are not an object");
  SelectionOptions o;
  o.rule = j.contains("rule")
               ? selection_rule_from_string(j["rule"].is_string() ? j["rule"].get<std::string>()
                                                                  : j["rule"].dump())
               : SelectionRule::kPoints;
  const auto number = [&](const char* key, double& value) {
    if (!j.contains(key)) return;
    if (!j[key].is_number()) throw InputError(where + ": selection." + key + " is not a number");
    value = j[key].get<double>();
  };
  number("horizon_cycles", o.horizon_cycles);
  number("min_recovery", o.min_recovery);
  number("min_deviation_sigma", o.min_deviation_sigma);
  number("no_fall_s", o.no_fall_s);
  number("sigma_floor", o.sigma_floor);
  if (j.contains("keep_zero_corrections")) {
    if (!j["keep_zero_corrections"].is_boolean()) {
      throw InputError(where + ": selection.keep_zero_corrections is not true or false");
    }
    o.keep_zero_corrections = j["keep_zero_corrections"].get<bool>();
  }
  return o;
}

namespace {

// The whole-cycle rule of SelectionOptions, over each run's points in time order (`runs`).
void select_cycles(const std::vector<Demonstration>& points,
                   const std::map<std::pair<int, int>, std::vector<std::size_t>>& runs,
                   const SensorModel& model, const SelectionOptions& o, std::vector<char>& keep,
                   SelectionReport& report) {
  const std::size_t half_cycle = static_cast<std::size_t>(std::max(1, model.T() / 2));
  for (const auto& [key, idx] : runs) {
    // The run cut into its cycles: a new one each time t wraps.
    std::vector<std::vector<std::size_t>> cycles;
    for (std::size_t n = 0; n < idx.size(); ++n) {
      if (n == 0 || points[idx[n]].t <= points[idx[n - 1]].t) cycles.emplace_back();
      cycles.back().push_back(idx[n]);
    }
    std::vector<double> mean_deviation;
    for (const auto& c : cycles) {
      double sum = 0.0;
      for (std::size_t i : c) sum += deviation(points[i], model, o.sigma_floor);
      mean_deviation.push_back(sum / static_cast<double>(c.size()));
    }
    for (std::size_t k = 0; k < cycles.size(); ++k) {
      const auto& c = cycles[k];
      ++report.cycles;
      const bool corrected = std::any_of(
          c.begin(), c.end(), [&](std::size_t i) { return !points[i].correction.is_zero(); });
      std::size_t* dropped = nullptr;
      if (!corrected && !o.keep_zero_corrections) {
        dropped = &report.zero_correction;
      } else if (mean_deviation[k] < o.min_deviation_sigma) {
        dropped = &report.near_mean;
      } else if (points[c.back()].time_to_fall_s <= o.no_fall_s) {
        dropped = &report.before_fall;
      } else if (k + 1 >= cycles.size() || cycles[k + 1].size() < half_cycle) {
        dropped = &report.unjudged;
      } else if (mean_deviation[k + 1] > (1 - o.min_recovery) * mean_deviation[k]) {
        dropped = &report.no_recovery;
      }
      if (dropped) {
        *dropped += c.size();
        continue;
      }
      ++report.cycles_kept;
      for (std::size_t i : c) keep[i] = 1;
    }
  }
}

}  // namespace

Selection select_good_examples(const DemonstrationSet& recorded, const SensorModel& model,
                               double timestep_s, const SelectionOptions& o) {
  if (!(timestep_s > 0) || !std::isfinite(timestep_s)) {
    throw InputError("selection: the walk cycle's timestep must be positive");
  }
  if (!(o.horizon_cycles > 0) || !(o.min_recovery >= 0 && o.min_recovery < 1) ||
      !(o.min_deviation_sigma >= 0) || !(o.no_fall_s >= 0) || !(o.sigma_floor > 0) ||
      !std::isfinite(o.horizon_cycles) || !std::isfinite(o.min_deviation_sigma) ||
      !std::isfinite(o.no_fall_s)) {
    throw InputError(
        "selection: options out of range (horizon_cycles > 0, 0 <= min_recovery < 1, "
        "min_deviation_sigma >= 0, no_fall_s >= 0, sigma_floor > 0)");
  }
  const auto& points = recorded.points;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].t < 0 || points[i].t >= model.T()) {
      throw InputError("selection: demonstration " + std::to_string(i) +
                       " has t = " + std::to_string(points[i].t) +
                       ", outside the sensor model's T = " + std::to_string(model.T()));
    }
  }
  const double horizon_s = o.horizon_cycles * model.T() * timestep_s;

  // Each run's points in time order.
  std::map<std::pair<int, int>, std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    runs[{points[i].session, points[i].run}].push_back(i);
  }
  std::vector<char> keep(points.size(), 0);
  SelectionReport report;
  report.rule = to_string(o.rule);
  report.total = points.size();
  for (auto& [key, idx] : runs) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return points[a].time_s < points[b].time_s;
    });
  }
  if (o.rule == SelectionRule::kCycles) select_cycles(points, runs, model, o, keep, report);
  for (auto& [key, idx] : runs) {
    if (o.rule != SelectionRule::kPoints) break;
    for (std::size_t n = 0; n < idx.size(); ++n) {
      const Demonstration& d = points[idx[n]];
      if (d.correction.is_zero() && !o.keep_zero_corrections) {
        ++report.zero_correction;
        continue;
      }
      const double dev = deviation(d, model, o.sigma_floor);
      if (dev < o.min_deviation_sigma) {
        ++report.near_mean;
        continue;
      }
      if (d.time_to_fall_s <= o.no_fall_s) {
        ++report.before_fall;
        continue;
      }
      // Rounding in time_s must not push the horizon one point further.
      const double target_s = d.time_s + horizon_s - 1e-9;
      const auto later =
          std::lower_bound(idx.begin() + static_cast<std::ptrdiff_t>(n), idx.end(), target_s,
                           [&](std::size_t a, double value) { return points[a].time_s < value; });
      if (later == idx.end()) {
        ++report.unjudged;
        continue;
      }
      if (deviation(points[*later], model, o.sigma_floor) > (1 - o.min_recovery) * dev) {
        ++report.no_recovery;
        continue;
      }
      keep[idx[n]] = 1;
    }
  }
  Selection out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (keep[i]) out.kept.points.push_back(points[i]);
  }
  report.kept = out.kept.size();
  out.report = report;
  return out;
}

}  // namespace gaitcoach::controller
