#include "controller/regress/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "controller/policy/policy_factory.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/text_file.hpp"

namespace gaitcoach::controller {
namespace {

namespace fs = std::filesystem;

std::string line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? ", line " + std::to_string(mark.line + 1) : "";
}

std::string kind_of(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    default:
      return "nothing";
  }
}

class CellReader {
 public:
  CellReader(const fs::path& file, std::size_t index) : file_(file), index_(index) {}

  void set_name(const std::string& name) { name_ = name; }

  // "scenario file 'F', line N, cell 'C' (cell 2 of the list), field 'trials'"
  std::string where(const YAML::Node& node, const std::string& field = "") const {
    std::string s = "scenario file '" + file_.string() + "'" + line_of(node) + ", ";
    s += name_.empty() ? "cell " + std::to_string(index_ + 1) + " of the list"
                       : "cell '" + name_ + "'";
    if (!field.empty()) s += ", field '" + field + "'";
    return s;
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) {
      throw InputError(where(node, field) + " must be a string, not " + kind_of(node));
    }
    return node.Scalar();
  }

  long long integer(const YAML::Node& node, const std::string& field, long long lo,
                    long long hi) const {
    long long v = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v)) {
      throw InputError(where(node, field) + " must be a whole number, not " + kind_of(node));
    }
    if (v < lo || v > hi) {
      throw InputError(where(node, field) + " must lie in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "] (got " + std::to_string(v) + ")");
    }
    return v;
  }

  double number(const YAML::Node& node, const std::string& field) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
      throw InputError(where(node, field) + " must be a finite number, not " + kind_of(node));
    }
    return v;
  }

  fs::path path(const YAML::Node& node, const std::string& field) const {
    const fs::path p = text(node, field);
    if (p.empty()) throw InputError(where(node, field) + " is an empty path");
    return p.is_absolute() ? p : (file_.parent_path() / p).lexically_normal();
  }

 private:
  const fs::path& file_;
  std::size_t index_;
  std::string name_;
};

const std::vector<std::string>& cell_fields() {
  static const std::vector<std::string> fields{"name",
                                               "cycle",
                                               "policy",
                                               "policy_dir",
                                               "uncertainty",
                                               "trials",
                                               "course_m",
                                               "seed",
                                               "physics",
                                               "gate_k",
                                               "correction_rate_mm_per_s",
                                               "correction_interval"};
  return fields;
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

ScenarioCell read_cell(const YAML::Node& node, std::size_t index, const fs::path& file) {
  CellReader r(file, index);
  if (!node.IsMap()) {
    throw InputError(r.where(node) + " must be a mapping of fields (" + joined(cell_fields()) +
                     "), not " + kind_of(node));
  }
  // Every key once, every key known; the name first so that later errors can name the cell.
  if (const YAML::Node name = node["name"]; name && name.IsScalar() && !name.Scalar().empty()) {
    r.set_name(name.Scalar());
  }
  std::map<std::string, YAML::Node> fields;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (key.empty()) throw InputError(r.where(kv.first) + " has a field without a name");
    if (std::find(cell_fields().begin(), cell_fields().end(), key) == cell_fields().end()) {
      throw InputError(r.where(kv.first) + " has an unknown field '" + key + "' (expected " +
                       joined(cell_fields()) + ")");
    }
    if (!fields.emplace(key, kv.second).second) {
      throw InputError(r.where(kv.first) + " gives the field '" + key + "' twice");
    }
  }
  if (!fields.count("name")) throw InputError(r.where(node) + " has no 'name'");

  ScenarioCell cell;
  cell.name = r.text(fields["name"], "name");
  static const std::regex kName("[A-Za-z0-9._-]+");
  if (!std::regex_match(cell.name, kName) || cell.name == "." || cell.name == "..") {
    throw InputError(r.where(fields["name"], "name") + " '" + cell.name +
                     "' may hold only letters, digits, '.', '_' and '-' (it names files)");
  }
  r.set_name(cell.name);
  if (!fields.count("cycle")) throw InputError(r.where(node) + " has no 'cycle' directory");

  cell.cycle = r.path(fields["cycle"], "cycle");
  std::error_code ignored;  // a path that cannot be looked at (a symlink loop) does not exist
  if (!fs::is_directory(cell.cycle, ignored)) {
    throw InputError(r.where(fields["cycle"], "cycle") + ": the cycle directory '" +
                     cell.cycle.string() + "' does not exist");
  }
  if (fields.count("policy")) {
    cell.policy = r.text(fields["policy"], "policy");
    const auto& names = policy_names();
    if (std::find(names.begin(), names.end(), cell.policy) == names.end()) {
      throw InputError(r.where(fields["policy"], "policy") + ": unknown policy '" + cell.policy +
                       "' (expected one of " + joined(names) + ")");
    }
  }
  if (fields.count("policy_dir") && !fields["policy_dir"].IsNull()) {
    cell.policy_dir = r.path(fields["policy_dir"], "policy_dir");
    if (!fs::is_directory(*cell.policy_dir, ignored)) {
      throw InputError(r.where(fields["policy_dir"], "policy_dir") + ": the policy directory '" +
                       cell.policy_dir->string() + "' does not exist");
    }
  }
  if (fields.count("uncertainty")) {
    const YAML::Node& u = fields["uncertainty"];
    const std::string spec = r.text(u, "uncertainty");
    if (spec == "none" || spec == "default") {
      cell.uncertainty = spec;
    } else {
      const fs::path p = r.path(u, "uncertainty");
      if (!fs::is_regular_file(p, ignored)) {
        throw InputError(r.where(u, "uncertainty") + " is neither none, default nor a file ('" +
                         p.string() + "' does not exist)");
      }
      cell.uncertainty = p.string();
    }
  }
  if (fields.count("trials")) {
    cell.trials = static_cast<int>(r.integer(fields["trials"], "trials", 1, 100000));
  }
  if (fields.count("course_m")) {
    cell.course_m = r.number(fields["course_m"], "course_m");
    if (cell.course_m <= 0.0 || cell.course_m > 1000.0) {
      throw InputError(r.where(fields["course_m"], "course_m") +
                       " must be a length in metres in (0, 1000]");
    }
  }
  if (fields.count("seed")) {
    cell.seed = static_cast<std::uint64_t>(r.integer(fields["seed"], "seed", 0, 2147483647LL));
  }
  if (fields.count("physics")) {
    const YAML::Node& node = fields["physics"];
    cell.physics = r.text(node, "physics");
    // The engines sim::parse_physics knows (test_scenario checks that the two lists agree).
    if (cell.physics != "bullet" && cell.physics != "mujoco") {
      throw InputError(r.where(node, "physics") + " names an unknown physics engine '" +
                       cell.physics + "' (expected bullet or mujoco)");
    }
  }
  if (fields.count("gate_k")) {
    const double k = r.number(fields["gate_k"], "gate_k");
    if (!(k > 0.0)) throw InputError(r.where(fields["gate_k"], "gate_k") + " must be positive");
    cell.options.gate_K = k;
  }
  if (fields.count("correction_rate_mm_per_s")) {
    const double rate = r.number(fields["correction_rate_mm_per_s"], "correction_rate_mm_per_s");
    if (rate < 0.0) {
      throw InputError(r.where(fields["correction_rate_mm_per_s"], "correction_rate_mm_per_s") +
                       " must not be negative (0: all at once)");
    }
    cell.options.max_correction_rate_mm_per_s = rate;
  }
  if (fields.count("correction_interval")) {
    cell.options.correction_interval = static_cast<int>(
        r.integer(fields["correction_interval"], "correction_interval", 1, 100000));
  }
  return cell;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const fs::path& file) {
  const std::string source = "scenario file '" + file.string() + "'";
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ", line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": not valid YAML or JSON (" + e.msg +
                     ")");
  }
  if (root.IsNull() || !root.IsDefined()) {
    throw InputError(source + " is empty; expected a 'cells:' list");
  }
  if (!root.IsMap()) {
    throw InputError(source + line_of(root) + ": expected a mapping with a 'cells:' list, not " +
                     kind_of(root));
  }
  YAML::Node cells;
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (key != "cells" && key != "description") {
      throw InputError(source + line_of(kv.first) + ": unknown top-level field '" + key +
                       "' (expected cells, description)");
    }
    if (!seen.insert(key).second) {
      throw InputError(source + line_of(kv.first) + " gives the field '" + key + "' twice");
    }
    if (key == "cells") cells = kv.second;
  }
  if (!cells.IsDefined()) throw InputError(source + " has no 'cells:' list");
  if (!cells.IsSequence() || cells.size() == 0) {
    throw InputError(source + line_of(cells) + ": 'cells' must be a non-empty list, not " +
                     kind_of(cells));
  }

  Scenario scenario;
  scenario.file = file;
  scenario.name = file.filename().string();
  std::map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    ScenarioCell cell = read_cell(cells[i], i, file);
    const auto [at, fresh] = names.emplace(cell.name, i);
    if (!fresh) {
      throw InputError(source + line_of(cells[i]) + ": cell " + std::to_string(i + 1) +
                       " repeats the name '" + cell.name + "' of cell " +
                       std::to_string(at->second + 1) + "; cell names must be unique");
    }
    scenario.cells.push_back(std::move(cell));
  }
  return scenario;
}

Scenario load_scenario(const fs::path& file) {
  std::string text;
  try {
    text = read_text_file(file);
  } catch (const InputError& e) {
    // read_text_file says "<file>: <why>"; the scenario's sentence names the file once.
    const std::string why = std::string(e.what()).substr(file.string().size() + 2);
    throw InputError("cannot read scenario file '" + file.string() + "': " + why);
  }
  return parse_scenario(text, file);
}

}  // namespace gaitcoach::controller
