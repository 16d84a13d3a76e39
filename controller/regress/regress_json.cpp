#include "controller/regress/regress_json.hpp"

#include <fstream>

#include "controller/study/build_info.hpp"
#include "controller/uses.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/error.hpp"
#include "robot/io/json_file.hpp"

namespace gaitcoach::controller {
namespace {

using ojson = nlohmann::ordered_json;

ojson or_null(const std::optional<double>& v) {
  return v ? ojson(*v) : ojson(nullptr);
}

ojson counts(const Evaluation& e) {
  const DistanceSummary s = summarize(e);
  return {{"trials", s.trials}, {"finished", s.finished}, {"median_cm", s.median_cm}};
}

ojson cell_config(const ScenarioCell& c) {
  return {{"name", c.name},
          {"cycle", c.cycle.string()},
          {"policy", c.policy},
          {"policy_dir", c.policy_dir ? ojson(c.policy_dir->string()) : ojson(nullptr)},
          {"uncertainty", c.uncertainty},
          {"trials", c.trials},
          {"course_m", c.course_m},
          {"seed", c.seed},
          {"physics", c.physics}};
}

ojson cell_json(const CellReport& c) {
  ojson j;
  j["name"] = c.cell.name;
  j["verdict"] = to_string(c.verdict);
  j["wall_time_s"] = c.wall_time_s;
  j["run_id"] = c.run_id != 0 ? ojson(c.run_id) : ojson(nullptr);
  j["config_hash"] = c.config_hash;
  j["config_changed"] = c.config_changed;
  j["config"] = cell_config(c.cell);
  j["error"] = c.error.empty() ? ojson(nullptr) : ojson(c.error);
  j["missing_baseline"] = c.missing_baseline.empty() ? ojson(nullptr) : ojson(c.missing_baseline);
  j["current"] = c.current ? counts(*c.current) : ojson(nullptr);
  if (c.baseline) {
    ojson b = counts(c.baseline->evaluation);
    b["source"] = c.baseline->source;
    b["run_id"] = c.baseline->run_id ? ojson(*c.baseline->run_id) : ojson(nullptr);
    b["config_hash"] = c.baseline->config_hash;
    j["baseline"] = b;
  } else {
    j["baseline"] = nullptr;
  }
  if (c.comparison) {
    const MannWhitneyResult& d = c.comparison->distance;
    j["distance"] = {{"test", "mann-whitney-u"},
                     {"method", to_string(d.method)},
                     {"u", d.u},
                     {"p_two_sided", d.p_two_sided},
                     {"p_current_lower", d.p_b_lower},
                     {"p_current_higher", d.p_b_higher},
                     {"median_baseline_cm", d.median_a},
                     {"median_current_cm", d.median_b},
                     {"median_change_cm", d.median_change},
                     {"median_change_percent", or_null(d.median_change_percent)},
                     {"change", to_string(c.comparison->distance_change)}};
    const FisherResult& f = c.comparison->finishes;
    j["finishes"] = {{"test", "fisher-exact"},
                     {"p_two_sided", f.p_two_sided},
                     {"p_less", f.p_less},
                     {"p_greater", f.p_greater},
                     {"baseline_rate", c.comparison->baseline_finish_rate},
                     {"current_rate", c.comparison->current_finish_rate},
                     {"change", to_string(c.comparison->finish_change)}};
  } else {
    j["distance"] = nullptr;
    j["finishes"] = nullptr;
  }
  if (c.paired) {
    const PairedComparison& p = *c.paired;
    j["paired"] = {{"pairs", p.pairs},
                   {"tie_cm", p.tie_cm},
                   {"shorter", p.shorter},
                   {"further", p.further},
                   {"tied", p.tied},
                   {"sign_test_p_two_sided", p.distance.p_two_sided},
                   {"finished_only_current", p.finished_only_candidate},
                   {"finished_only_baseline", p.finished_only_baseline},
                   {"mcnemar_p_two_sided", p.finishing.p_two_sided}};
  } else {
    j["paired"] = nullptr;
  }
  j["evaluation"] = c.current ? evaluation_to_json(*c.current) : ojson(nullptr);
  return j;
}

}  // namespace

nlohmann::ordered_json regress_to_json(const RegressReport& r) {
  ojson j;
  j["format"] = kRegressFormat;
  j["version"] = kRegressFormatVersion;
  j["scenario"] = r.scenario;
  j["scenario_file"] = r.scenario_file.string();
  j["regress_run"] = r.regress_run_id != 0 ? ojson(r.regress_run_id) : ojson(nullptr);
  j["label"] = r.label;
  j["run_time"] = r.run_time;
  j["git_commit"] = r.git_commit;
  j["gaitcoach"] = version();
  j["alpha"] = r.alpha;
  j["baseline"] = r.baseline;
  j["baseline_updated"] = r.baseline_updated;
  j["exit_status"] = exit_status(r);
  j["summary"] = {{"cells", r.cells.size()},
                  {"no_change", r.count(CellVerdict::kNoChange)},
                  {"regressed", r.count(CellVerdict::kRegressed)},
                  {"improved", r.count(CellVerdict::kImproved)},
                  {"mixed", r.count(CellVerdict::kMixed)},
                  {"no_baseline", r.count(CellVerdict::kNoBaseline)},
                  {"errors", r.count(CellVerdict::kError)}};
  j["cells"] = ojson::array();
  for (const auto& c : r.cells) j["cells"].push_back(cell_json(c));
  return j;
}

RegressFileCells read_regress_json(const std::filesystem::path& given) {
  RegressFileCells out;
  std::error_code ignored;  // a path that cannot be looked at is read, and refused, as a file
  out.path = std::filesystem::is_directory(given, ignored) ? given / "regress.json" : given;
  const std::string source = "baseline file '" + out.path.string() + "'";
  const nlohmann::json j = read_json_file(out.path, "the baseline regress.json");
  if (!j.is_object() || !j.contains("format") || j["format"] != kRegressFormat) {
    throw InputError(source +
                     " is not a regress.json written by gaitcoach regress (field "
                     "'format' is not \"" +
                     std::string(kRegressFormat) + "\")");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() > kRegressFormatVersion) {
    throw InputError(source + ": field 'version' is missing or newer than " +
                     std::to_string(kRegressFormatVersion));
  }
  if (!j.contains("cells") || !j["cells"].is_array()) {
    throw InputError(source + ": field 'cells' is missing or not a list");
  }
  const std::string when = j.contains("run_time") && j["run_time"].is_string()
                               ? j["run_time"].get<std::string>()
                               : std::string("?");
  for (std::size_t i = 0; i < j["cells"].size(); ++i) {
    const nlohmann::json& c = j["cells"][i];
    const std::string where = source + ", cell " + std::to_string(i + 1);
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string() ||
        c["name"].get<std::string>().empty()) {
      throw InputError(where + ": field 'name' is missing or not a string");
    }
    const std::string name = c["name"].get<std::string>();
    if (out.cells.count(name) || out.unusable.count(name)) {
      throw InputError(where + ": the cell name '" + name + "' appears twice");
    }
    if (!c.contains("evaluation")) {
      throw InputError(where + " ('" + name + "'): field 'evaluation' is missing");
    }
    if (c["evaluation"].is_null()) {
      out.unusable[name] = "the cell did not run in the baseline file " + out.path.string();
      continue;
    }
    BaselineCell b;
    b.evaluation =
        evaluation_from_json(c["evaluation"], where + " ('" + name + "'), field 'evaluation'");
    b.source = "file " + out.path.string() + " (" + when + ")";
    // run_id stays unset: the file's run ids may belong to another history.
    if (c.contains("config_hash") && c["config_hash"].is_string()) {
      b.config_hash = c["config_hash"].get<std::string>();
    }
    out.cells.emplace(name, std::move(b));
  }
  return out;
}

}  // namespace gaitcoach::controller
