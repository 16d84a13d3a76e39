#include "controller/regress/regress.hpp"

#include <chrono>
#include <cstdio>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/policy/policy_factory.hpp"
#include "controller/regress/regress_json.hpp"
#include "controller/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/formatted.hpp"

namespace gaitcoach::controller {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLabelPrefix = " regress/";

std::string in_history(const History& history) {
  return "history file '" + history.path().string() + "'";
}

BaselineCell from_history(const History& history, const RunRecord& run) {
  BaselineCell b;
  b.evaluation = history.load(run.run_id);
  b.source = "history run " + std::to_string(run.run_id) + " (" + run.info.run_time + ", commit " +
             run.info.git_commit + ")";
  b.run_id = run.run_id;
  b.config_hash = cell_config_hash(run.info.config_hash);
  return b;
}

std::string cell_where(const Scenario& scenario, const ScenarioCell& cell) {
  return "scenario file '" + scenario.file.string() + "', cell '" + cell.name + "'";
}

std::string engine_of(const CycleDirectory& cycle) {
  const auto it = cycle.info.find("engine");
  return it != cycle.info.end() && it->is_string() ? it->get<std::string>() : "";
}

}  // namespace

BaselineSpec parse_baseline_spec(const std::string& text) {
  BaselineSpec spec;
  if (text == "latest") return spec;
  if (text == "marked") {
    spec.kind = BaselineSpec::Kind::kMarked;
    return spec;
  }
  if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
    if (text.size() > 18) throw InputError("--baseline run id " + text + " is too large");
    spec.kind = BaselineSpec::Kind::kRun;
    spec.run_id = std::stoll(text);
    return spec;
  }
  std::error_code ignored;  // a path that cannot be looked at is no baseline either
  if (text.empty() || !fs::exists(text, ignored)) {
    throw InputError("--baseline '" + text +
                     "' is neither latest, marked, a history run id nor an existing regress.json");
  }
  spec.kind = BaselineSpec::Kind::kFile;
  spec.file = text;
  return spec;
}

std::string describe(const BaselineSpec& spec) {
  switch (spec.kind) {
    case BaselineSpec::Kind::kLatest:
      return "latest: each cell's previous run";
    case BaselineSpec::Kind::kMarked:
      return "marked: each cell's marked baseline";
    case BaselineSpec::Kind::kRun:
      return "regress run of history run " + std::to_string(spec.run_id);
    case BaselineSpec::Kind::kFile:
      return "file " + spec.file.string();
  }
  return "";
}

std::string regress_config_hash(const std::string& cell_hash, const std::string& label) {
  return cell_hash + kLabelPrefix + label;
}

std::optional<std::string> regress_label(const std::string& config_hash) {
  const auto at = config_hash.find(kLabelPrefix);
  if (at == std::string::npos) return std::nullopt;
  return config_hash.substr(at + std::char_traits<char>::length(kLabelPrefix));
}

std::string cell_config_hash(const std::string& config_hash) {
  return config_hash.substr(0, config_hash.find(kLabelPrefix));
}

Baselines resolve_baselines(const BaselineSpec& spec, const Scenario& scenario,
                            const History& history, const std::string& own_label) {
  Baselines out;
  switch (spec.kind) {
    case BaselineSpec::Kind::kLatest:
      for (const auto& cell : scenario.cells) {
        auto runs = history.runs({scenario.name, cell.name});
        if (!own_label.empty()) {
          std::erase_if(runs, [&](const RunRecord& r) {
            return regress_label(r.info.config_hash) == own_label;
          });
        }
        if (runs.empty()) {
          out.missing[cell.name] =
              "no earlier run of this cell of " + scenario.name + " in the " + in_history(history);
        } else {
          out.cells[cell.name] = from_history(history, runs.back());
        }
      }
      break;
    case BaselineSpec::Kind::kMarked:
      for (const auto& cell : scenario.cells) {
        const auto run = history.baseline(cell.name);
        if (!run) {
          out.missing[cell.name] = "the cell has no marked baseline in the " + in_history(history) +
                                   " (mark one with --update-baseline)";
        } else if (run->info.scenario != scenario.name) {
          out.missing[cell.name] = "the cell's marked baseline, history run " +
                                   std::to_string(run->run_id) + ", belongs to scenario '" +
                                   run->info.scenario + "', not " + scenario.name;
        } else {
          out.cells[cell.name] = from_history(history, *run);
        }
      }
      break;
    case BaselineSpec::Kind::kRun: {
      const auto run = history.run(spec.run_id);
      if (!run) {
        throw InputError("--baseline " + std::to_string(spec.run_id) + ": the " +
                         in_history(history) + " has no run with that id");
      }
      const auto label = regress_label(run->info.config_hash);
      if (!label) {
        throw InputError("--baseline " + std::to_string(spec.run_id) + ": history run " +
                         std::to_string(spec.run_id) + " (scenario '" + run->info.scenario +
                         "', cell '" + run->info.cell +
                         "') was not recorded by gaitcoach regress; give a regress run id");
      }
      std::map<std::string, RunRecord> group;
      for (const auto& r : history.runs({run->info.scenario, ""})) {
        if (regress_label(r.info.config_hash) == label) group.emplace(r.info.cell, r);
      }
      for (const auto& cell : scenario.cells) {
        const auto it = group.find(cell.name);
        if (it == group.end()) {
          out.missing[cell.name] = "the regress run of history run " + std::to_string(spec.run_id) +
                                   " (scenario '" + run->info.scenario +
                                   "') has no cell of this name";
        } else {
          out.cells[cell.name] = from_history(history, it->second);
        }
      }
      break;
    }
    case BaselineSpec::Kind::kFile: {
      RegressFileCells file = read_regress_json(spec.file);
      for (const auto& cell : scenario.cells) {
        if (auto it = file.cells.find(cell.name); it != file.cells.end()) {
          out.cells[cell.name] = std::move(it->second);
        } else if (auto why = file.unusable.find(cell.name); why != file.unusable.end()) {
          out.missing[cell.name] = why->second;
        } else {
          out.missing[cell.name] = "the baseline file " + file.path.string() + " has no such cell";
        }
      }
      break;
    }
  }
  return out;
}

std::string to_string(CellVerdict verdict) {
  switch (verdict) {
    case CellVerdict::kNoChange:
      return "~";
    case CellVerdict::kRegressed:
      return "regressed";
    case CellVerdict::kImproved:
      return "improved";
    case CellVerdict::kMixed:
      return "mixed";
    case CellVerdict::kNoBaseline:
      return "no baseline";
    case CellVerdict::kError:
      return "error";
  }
  return "";
}

bool fails(CellVerdict verdict) {
  return verdict == CellVerdict::kRegressed || verdict == CellVerdict::kMixed;
}

int RegressReport::count(CellVerdict verdict) const {
  int n = 0;
  for (const auto& c : cells) n += c.verdict == verdict ? 1 : 0;
  return n;
}

bool RegressReport::regressed() const {
  for (const auto& c : cells) {
    if (fails(c.verdict)) return true;
  }
  return false;
}

bool RegressReport::errors() const {
  return count(CellVerdict::kError) > 0;
}

double RegressReport::wall_time_s() const {
  double total = 0.0;
  for (const auto& c : cells) total += c.wall_time_s;
  return total;
}

int exit_status(const RegressReport& report) {
  if (report.regressed()) return kExitRegressed;
  if (report.errors()) return kExitCellError;
  return 0;
}

namespace {

// A cell ready to run: everything that can be wrong with the input fails here, before hours
// of simulation.
struct PreparedCell {
  std::unique_ptr<CycleDirectory> cycle;  // kept alive and in place for the policy
  std::string engine;
  std::unique_ptr<WalkPolicy> policy;
  CellSetup setup;
};

std::vector<PreparedCell> prepare_cells(const Scenario& scenario, const CellSetupFunction& setup) {
  std::vector<PreparedCell> prepared;
  for (const auto& cell : scenario.cells) {
    try {
      PreparedCell p;
      p.cycle = std::make_unique<CycleDirectory>(load_cycle_directory(cell.cycle));
      p.engine = engine_of(*p.cycle);
      p.policy = make_policy(cell.policy, *p.cycle, cell.policy_dir, cell.options);
      p.setup = setup(cell);
      prepared.push_back(std::move(p));
    } catch (const InputError& e) {
      throw InputError(cell_where(scenario, cell) + ": " + e.what());
    }
  }
  return prepared;
}

EvaluationSpec cell_spec(const ScenarioCell& cell, const RegressOptions& options) {
  EvaluationSpec spec;
  spec.course_m = cell.course_m;
  spec.trials = cell.trials;
  spec.seed = cell.seed;
  spec.threads = options.threads;
  spec.record = TrialRecording::kNone;
  return spec;
}

}  // namespace

void run_regress_trials(const Scenario& scenario, const RegressOptions& options,
                        const CellSetupFunction& setup,
                        const std::function<void(const std::string&)>& log) {
  std::vector<PreparedCell> prepared = prepare_cells(scenario, setup);
  for (std::size_t i = 0; i < scenario.cells.size(); ++i) {
    try {
      TrialStore* store = options.cell_store ? options.cell_store(i) : nullptr;
      evaluate(*prepared[i].policy, prepared[i].setup.factory,
               cell_spec(scenario.cells[i], options), {}, store);
    } catch (const std::exception& e) {
      // The cell's missing trials run again when the shards are gathered, and its error is
      // reported there.
      if (log) log(scenario.cells[i].name + ": " + e.what());
    }
  }
}

RegressReport run_regress(const Scenario& scenario, History& history, const RegressOptions& options,
                          const CellSetupFunction& setup,
                          const std::function<void(const std::string&)>& log) {
  if (!(options.alpha > 0.0 && options.alpha < 1.0)) {
    throw InputError("--alpha must lie strictly between 0 and 1");
  }
  std::vector<PreparedCell> prepared = prepare_cells(scenario, setup);
  const Baselines baselines = resolve_baselines(options.baseline, scenario, history, options.label);

  RegressReport report;
  report.scenario = scenario.name;
  report.scenario_file = scenario.file;
  report.label = options.label;
  report.run_time = options.run_time;
  report.git_commit = options.git_commit;
  report.alpha = options.alpha;
  report.baseline = describe(options.baseline);

  for (std::size_t i = 0; i < scenario.cells.size(); ++i) {
    const ScenarioCell& cell = scenario.cells[i];
    PreparedCell& p = prepared[i];
    CellReport r;
    r.cell = cell;
    r.config_hash = p.setup.config_hash;
    const auto start = std::chrono::steady_clock::now();
    try {
      TrialStore* store = options.cell_store ? options.cell_store(i) : nullptr;
      EvaluationRun run = evaluate(*p.policy, p.setup.factory, cell_spec(cell, options), {}, store);
      run.evaluation.cycle = cell.cycle.string();
      run.evaluation.engine = p.engine;
      run.evaluation.uncertainty = cell.uncertainty;
      r.current = std::move(run.evaluation);
    } catch (const std::exception& e) {
      r.verdict = CellVerdict::kError;
      r.error = e.what();
    }
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    if (r.current) {
      RunInfo info;
      info.run_time = options.run_time;
      info.git_commit = options.git_commit;
      info.config_hash = regress_config_hash(r.config_hash, options.label);
      info.scenario = scenario.name;
      info.cell = cell.name;
      if (!options.run_key.empty()) info.run_key = options.run_key + "/" + std::to_string(i);
      r.run_id = history.record(*r.current, info);
      if (report.regress_run_id == 0) report.regress_run_id = r.run_id;

      if (const auto b = baselines.cells.find(cell.name); b != baselines.cells.end()) {
        r.baseline = b->second;
        r.config_changed =
            !r.baseline->config_hash.empty() && r.baseline->config_hash != r.config_hash;
        if (r.baseline->evaluation.trials.empty()) {
          r.missing_baseline = "the baseline (" + r.baseline->source + ") has no trials";
        } else {
          r.comparison = compare_stability(r.baseline->evaluation, *r.current, options.alpha);
          // Pairs need the same worlds: the same course and uncertainty (a changed cycle or
          // policy pairs like two policies do).
          const Evaluation& b = r.baseline->evaluation;
          const auto mismatch = pairing_mismatch(
              {{{"course_cm", b.course_cm}, {"uncertainty", b.uncertainty}},
               {{"course_cm", r.current->course_cm}, {"uncertainty", r.current->uncertainty}}},
              {"baseline", "current"});
          if (!mismatch) {
            try {
              r.paired = compare_paired(b.trials, r.current->trials, kDefaultTieCm, b.course_cm);
            } catch (const InputError&) {
              // No seed in common: nothing to pair.
            }
          }
          switch (r.comparison->verdict) {
            case Verdict::kNoChange:
              r.verdict = CellVerdict::kNoChange;
              break;
            case Verdict::kRegressed:
              r.verdict = CellVerdict::kRegressed;
              break;
            case Verdict::kImproved:
              r.verdict = CellVerdict::kImproved;
              break;
            case Verdict::kMixed:
              r.verdict = CellVerdict::kMixed;
              break;
          }
        }
      } else {
        r.missing_baseline = baselines.missing.at(cell.name);
      }
    }
    if (log) {
      std::string line = cell.name + ": " + to_string(r.verdict);
      if (r.current) {
        line += ", median " + formatted("%.1f", summarize(*r.current).median_cm) + " cm";
      }
      if (!r.error.empty()) line += " (" + r.error + ")";
      if (!r.missing_baseline.empty()) line += " (" + r.missing_baseline + ")";
      line += ", " + formatted("%.1f", r.wall_time_s) + " s";
      log(line);
    }
    report.cells.push_back(std::move(r));
  }

  if (options.update_baseline) {
    for (const auto& c : report.cells) {
      if (c.run_id != 0) history.mark_baseline(c.run_id);
    }
    report.baseline_updated = true;
  }
  return report;
}

std::vector<TrendPoint> cell_trend(const History& history, const std::string& scenario,
                                   const std::string& cell) {
  // From the runs themselves: a run's finishes depend on its own course length.
  std::vector<TrendPoint> points;
  for (const auto& r : history.runs({scenario, cell})) {
    const DistanceSummary s = summarize(history.load(r.run_id));
    TrendPoint p;
    p.run_id = r.run_id;
    p.run_time = r.info.run_time;
    p.git_commit = r.info.git_commit;
    p.trials = s.trials;
    p.median_cm = s.median_cm;
    p.finish_rate = s.trials > 0 ? static_cast<double>(s.finished) / s.trials : 0.0;
    points.push_back(p);
  }
  return points;
}

}  // namespace gaitcoach::controller
