#include "controller/loop/trial_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "controller/uses.hpp"

namespace gaitcoach::controller {
namespace {

// A column of the one vocabulary: its name, the value a record gives it, and how a value read
// back fills a record.
struct Column {
  std::string name;
  std::function<double(const TrialRecord&)> get;
  std::function<void(TrialRecord&, double)> set;
};

Observation& seen_of(TrialRecord& r) {
  if (!r.seen) r.seen.emplace();
  return *r.seen;
}
JointCommand& command_of(TrialRecord& r) {
  if (!r.command) r.command.emplace();
  return *r.command;
}
double flag(const std::optional<bool>& b) {
  return b ? static_cast<double>(*b) : NAN;
}
std::optional<bool> flag_of(double v) {
  if (std::isnan(v)) return std::nullopt;
  return v != 0.0;
}

std::vector<Joint> every_joint() {
  std::vector<Joint> out;
  for (const auto& info : joint_table()) out.push_back(info.joint);
  return out;
}

void add_commands(std::vector<Column>& c, const std::vector<Joint>& joints) {
  for (Joint j : joints) {
    c.push_back({command_column(j),
                 [j](const TrialRecord& r) { return r.command ? r.command->position_rad[j] : NAN; },
                 [j](TrialRecord& r, double v) { command_of(r).position_rad[j] = v; }});
  }
}

void add_measured(std::vector<Column>& c, const std::vector<Joint>& joints,
                  const std::string& prefix) {
  for (Joint j : joints) {
    c.push_back({prefix + std::string(joint_name(j)) + "_rad",
                 [j](const TrialRecord& r) { return r.measured_rad[j]; },
                 [j](TrialRecord& r, double v) { r.measured_rad[j] = v; }});
  }
}

void add_sensors(std::vector<Column>& c) {
  for (std::size_t k = 0; k < kSensorChannelCount; ++k) {
    c.push_back({sensor_channel_names()[k], [k](const TrialRecord& r) { return r.sensors[k]; },
                 [k](TrialRecord& r, double v) { r.sensors[k] = v; }});
  }
}

// A vector of the ground truth, component k: torso_x_m, l_sole_y_m, ...
void add_seen_vector(std::vector<Column>& c, const std::string& prefix,
                     Eigen::Vector3d Observation::*member) {
  const char* axes[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    c.push_back({prefix + axes[k] + "_m",
                 [member, k](const TrialRecord& r) { return r.seen ? (*r.seen.*member)[k] : NAN; },
                 [member, k](TrialRecord& r, double v) { (seen_of(r).*member)[k] = v; }});
  }
}

void add_seen_number(std::vector<Column>& c, const std::string& name, double Observation::*member) {
  c.push_back({name, [member](const TrialRecord& r) { return r.seen ? *r.seen.*member : NAN; },
               [member](TrialRecord& r, double v) { seen_of(r).*member = v; }});
}

void add_torso(std::vector<Column>& c) {
  add_seen_vector(c, "torso_", &Observation::torso_position_m);
  add_seen_number(c, "torso_roll_rad", &Observation::torso_roll_rad);
  add_seen_number(c, "torso_pitch_rad", &Observation::torso_pitch_rad);
  add_seen_number(c, "torso_yaw_rad", &Observation::torso_yaw_rad);
}

void add_feet(std::vector<Column>& c) {
  add_seen_vector(c, "l_sole_", &Observation::left_sole_m);
  add_seen_vector(c, "r_sole_", &Observation::right_sole_m);
  for (const auto& contact : {std::pair{"l_contact", &Observation::left_contact},
                              std::pair{"r_contact", &Observation::right_contact}}) {
    bool Observation::*member = contact.second;
    c.push_back(
        {contact.first,
         [member](const TrialRecord& r) { return r.seen ? (*r.seen.*member ? 1.0 : 0.0) : NAN; },
         [member](TrialRecord& r, double v) { seen_of(r).*member = v != 0.0; }});
  }
}

void add_policy(std::vector<Column>& c) {
  c.push_back({"corrected", [](const TrialRecord& r) { return flag(r.corrected); },
               [](TrialRecord& r, double v) { r.corrected = flag_of(v); }});
  c.push_back({"gate_open", [](const TrialRecord& r) { return flag(r.gate_open); },
               [](TrialRecord& r, double v) { r.gate_open = flag_of(v); }});
  const char* names[] = {"correction_left_x_mm", "correction_left_y_mm", "correction_right_x_mm",
                         "correction_right_y_mm"};
  for (std::size_t k = 0; k < 4; ++k) {
    c.push_back(
        {names[k],
         [k](const TrialRecord& r) { return r.correction ? r.correction->as_array()[k] : NAN; },
         [k](TrialRecord& r, double v) {
           if (std::isnan(v)) return;
           auto a = r.correction ? r.correction->as_array() : std::array<double, 4>{};
           a[k] = v;
           r.correction = FootCorrection::from_array(a);
         }});
  }
}

Column time_column() {
  return {"time_s", [](const TrialRecord& r) { return r.time_s; },
          [](TrialRecord& r, double v) { r.time_s = v; }};
}

Column t_column() {
  return {"t", [](const TrialRecord& r) { return static_cast<double>(r.t); },
          [](TrialRecord& r, double v) { r.t = static_cast<int>(std::lround(v)); }};
}

std::vector<Column> columns_of(TrialCsv form) {
  std::vector<Column> c;
  switch (form) {
    case TrialCsv::kWalk:
      c.push_back(time_column());
      c.push_back({"phase", [](const TrialRecord& r) { return r.phase.value_or(-1.0); },
                   [](TrialRecord& r, double v) {
                     r.phase = v >= 0 ? std::optional<double>(v) : std::nullopt;
                   }});
      add_commands(c, every_joint());
      add_measured(c, every_joint(), "pos_");
      add_sensors(c);
      add_torso(c);
      add_feet(c);
      break;
    case TrialCsv::kPath:
    case TrialCsv::kFull:
      c.push_back(time_column());
      c.push_back(t_column());
      add_torso(c);
      if (form == TrialCsv::kFull) {
        const std::vector<Joint> paper(paper_joints().begin(), paper_joints().end());
        add_commands(c, paper);
        add_measured(c, paper, "pos_");
        add_sensors(c);
        add_policy(c);
      }
      break;
    case TrialCsv::kRun:
      c.push_back({"cycle", [](const TrialRecord& r) { return static_cast<double>(r.cycle); },
                   [](TrialRecord& r, double v) { r.cycle = std::lround(v); }});
      c.push_back(time_column());
      c.push_back({"safety_state",
                   [](const TrialRecord& r) {
                     return r.safety ? static_cast<double>(static_cast<int>(*r.safety)) : NAN;
                   },
                   [](TrialRecord& r, double v) {
                     if (!std::isnan(v)) r.safety = static_cast<SafetyState>(std::lround(v));
                   }});
      c.push_back({"stiffness_max",
                   [](const TrialRecord& r) -> double {
                     if (!r.command) return NAN;
                     return *std::max_element(r.command->stiffness.begin(),
                                              r.command->stiffness.end());
                   },
                   [](TrialRecord& r, double v) { command_of(r).stiffness.fill(v); }});
      add_commands(c, every_joint());
      add_measured(c, every_joint(), "meas_");
      break;
  }
  return c;
}

}  // namespace

std::string command_column(Joint j) {
  return "cmd_" + std::string(joint_name(j)) + "_rad";
}
std::string position_column(Joint j) {
  return "pos_" + std::string(joint_name(j)) + "_rad";
}

TrialRecord TrialRecorder::record(const LoopCycle& cycle) {
  TrialRecord r;
  r.cycle = cycle.index;
  r.time_s = cycle.frame.time_s;
  r.phase = controller_.phase();
  r.t = controller_.cycle_position();
  if (cycle.written) r.command = cycle.command;
  r.measured_rad = cycle.frame.joint_position_rad;
  r.sensors = sensor_channels(cycle.frame);
  if (cycle.seen != nullptr) r.seen = *cycle.seen;
  const auto corrected = controller_.corrected_cycles();
  if (corrected) r.corrected = *corrected > corrected_before_;
  corrected_before_ = corrected.value_or(0);
  r.gate_open = controller_.gate_open();
  r.correction = controller_.foot_correction();
  return r;
}

std::vector<SensorReading> sensor_readings(const std::vector<TrialRecord>& records) {
  std::vector<SensorReading> out;
  out.reserve(records.size());
  for (const TrialRecord& r : records) out.push_back(r.sensors);
  return out;
}

std::vector<std::string> trial_csv_columns(TrialCsv form) {
  std::vector<std::string> names;
  for (const Column& c : columns_of(form)) names.push_back(c.name);
  return names;
}

struct TrialRows::Columns {
  std::vector<Column> columns;
};

TrialRows::TrialRows(TrialCsv form) : columns_(new Columns{columns_of(form)}) {
  for (const Column& c : columns_->columns) table_.columns.push_back(c.name);
}

TrialRows::~TrialRows() = default;

void TrialRows::add(const TrialRecord& record) {
  std::vector<double> row;
  row.reserve(columns_->columns.size());
  for (const Column& c : columns_->columns) row.push_back(c.get(record));
  table_.rows.push_back(std::move(row));
}

CsvTable trial_table(const std::vector<TrialRecord>& records, TrialCsv form) {
  TrialRows rows(form);
  for (const TrialRecord& r : records) rows.add(r);
  return rows.table();
}

void write_trial_csv(const std::filesystem::path& path, const std::vector<TrialRecord>& records,
                     TrialCsv form) {
  write_csv(path, trial_table(records, form));
}

std::vector<TrialRecord> read_trial_csv(const std::filesystem::path& path, TrialCsv form) {
  // A walk recording holds only finite numbers; an evaluation's has nan where a policy has
  // nothing to say.
  const CsvTable table = read_csv(path, form != TrialCsv::kWalk);
  const std::vector<Column> columns = columns_of(form);
  std::vector<std::size_t> index;
  for (const Column& c : columns) index.push_back(table.column(c.name));
  std::vector<TrialRecord> records(table.rows.size());
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    records[i].cycle = static_cast<long>(i);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      columns[k].set(records[i], table.rows[i][index[k]]);
    }
  }
  return records;
}

std::string trial_csv_name(std::size_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "trial_%03zu.csv", index);
  return name;
}

}  // namespace gaitcoach::controller
