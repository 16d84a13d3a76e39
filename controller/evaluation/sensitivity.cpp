#include "controller/evaluation/sensitivity.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <mutex>
#include <sstream>

#include "controller/evaluation/evaluation.hpp"
#include "controller/evaluation/parallel.hpp"
#include "controller/uses.hpp"
#include "controller/walk/walk_engine.hpp"
#include "reports/png_write.hpp"
#include "reports/sensitivity_figure.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"

namespace gaitcoach::controller {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    out.push_back(trim(text.substr(start, comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// One work item: trial `trial` of cell `cell`, the playback's or the engine's.
struct Work {
  std::size_t cell = 0;
  int trial = 0;
  bool engine = false;
};

struct Done {
  EvaluatedTrial playback;
  WalkTrialOutcome engine;
};

nlohmann::ordered_json engine_trial_json(const WalkTrialOutcome& t) {
  return {{"seed", t.seed},
          {"completed", t.completed},
          {"fell", t.fell},
          {"distance_m", t.distance_m},
          {"duration_s", t.duration_s}};
}

nlohmann::ordered_json playback_trial_json(const TrialResult& t) {
  return {{"seed", t.seed},
          {"distance_cm", t.distance_cm},
          {"fell", t.fell},
          {"time_s", t.time_s},
          {"fall_direction", to_string(t.fall_direction)}};
}

}  // namespace

std::optional<int> SensitivityCellResult::engine_completed() const {
  if (engine_trials.empty()) return std::nullopt;
  return static_cast<int>(std::count_if(engine_trials.begin(), engine_trials.end(),
                                        [](const WalkTrialOutcome& t) { return t.completed; }));
}

SensitivityResult run_sensitivity(const WalkPolicy& playback, const SensitivitySetupFunction& setup,
                                  const SensitivitySpec& spec,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  if (spec.sources.empty()) throw InputError("sensitivity: no uncertainty source to vary");
  if (spec.scales.empty()) throw InputError("sensitivity: no scale to set the sources to");
  if (spec.trials < 1) throw InputError("sensitivity: need at least one trial");
  if (!(spec.course_m > 0)) throw InputError("sensitivity: the course must be longer than 0 m");

  SensitivityResult result;
  result.spec = spec;
  std::vector<RobotFactory> factories;
  for (const auto& source : spec.sources) {
    for (double scale : spec.scales) {
      SensitivityCellResult cell;
      cell.cell = {source, scale};
      SensitivityCellSetup s = setup(cell.cell);
      factories.push_back(std::move(s.factory));
      cell.uncertainty = std::move(s.uncertainty);
      cell.label = std::move(s.label);
      result.cells.push_back(std::move(cell));
    }
  }

  std::vector<Work> work;
  for (std::size_t c = 0; c < result.cells.size(); ++c) {
    for (int i = 0; i < spec.trials; ++i) {
      work.push_back({c, i, false});
      if (spec.engine) work.push_back({c, i, true});
    }
  }
  EvaluationSpec evaluation;
  evaluation.course_m = spec.course_m;
  evaluation.max_time_s = spec.max_time_s;
  evaluation.record = TrialRecording::kNone;
  std::optional<WalkTrialSpec> engine = spec.engine;
  if (engine) engine->record = false;

  std::vector<TrialStore*> playback_stores(result.cells.size(), nullptr);
  std::vector<WalkTrialStore*> engine_stores(result.cells.size(), nullptr);
  for (std::size_t c = 0; c < result.cells.size(); ++c) {
    if (spec.playback_store) playback_stores[c] = spec.playback_store(c);
    if (spec.engine && spec.engine_store) engine_stores[c] = spec.engine_store(c);
  }
  std::vector<Done> done(work.size());
  std::vector<std::size_t> missing;
  std::size_t total = work.size();  // the trials kept or run here
  for (std::size_t k = 0; k < work.size(); ++k) {
    const Work& w = work[k];
    const auto trial = static_cast<std::size_t>(w.trial);
    bool kept = false, wanted = true;
    if (w.engine && engine_stores[w.cell]) {
      if (auto t = engine_stores[w.cell]->kept(trial)) done[k].engine = std::move(*t), kept = true;
      wanted = engine_stores[w.cell]->wanted(trial);
    } else if (!w.engine && playback_stores[w.cell]) {
      if (auto t = playback_stores[w.cell]->kept(trial))
        done[k].playback = std::move(*t), kept = true;
      wanted = playback_stores[w.cell]->wanted(trial);
    }
    if (!kept && wanted) missing.push_back(k);
    if (!kept && !wanted) --total;  // another shard's trial
  }

  std::mutex progress_mutex;
  std::size_t finished = total - missing.size();
  if (progress && finished > 0) progress(finished, total);
  std::vector<Done> ran = parallel_map<Done>(missing.size(), spec.threads, [&](std::size_t m) {
    const Work& w = work[missing[m]];
    const auto trial = static_cast<std::size_t>(w.trial);
    const std::uint64_t seed = spec.seed + static_cast<std::uint64_t>(w.trial);
    auto robot = factories[w.cell](seed);
    Done d;
    if (w.engine) {
      auto walker = make_walk_engine(engine->engine);
      d.engine = run_walk_trial(*robot, *walker, *engine, seed);
      if (engine_stores[w.cell]) engine_stores[w.cell]->keep(trial, d.engine);
    } else {
      auto controller = playback.start(robot->cycle_s());
      d.playback = run_evaluation_trial(*controller, *robot, evaluation, seed);
      if (playback_stores[w.cell]) playback_stores[w.cell]->keep(trial, d.playback);
    }
    if (progress) {
      std::lock_guard lock(progress_mutex);
      progress(++finished, total);
    }
    return d;
  });
  for (std::size_t m = 0; m < missing.size(); ++m) done[missing[m]] = std::move(ran[m]);

  for (auto& cell : result.cells) {
    cell.evaluation.policy = playback.name();
    cell.evaluation.course_cm = 100.0 * spec.course_m;
    cell.evaluation.seed = spec.seed;
    cell.evaluation.uncertainty = cell.label;
  }
  for (std::size_t k = 0; k < work.size(); ++k) {
    SensitivityCellResult& cell = result.cells[work[k].cell];
    if (work[k].engine) {
      cell.engine_trials.push_back(done[k].engine);
    } else {
      cell.evaluation.trials.push_back(done[k].playback.result);
      if (done[k].playback.timed_out) ++cell.timed_out;
    }
  }
  return result;
}

std::vector<std::string> parse_source_list(const std::string& text,
                                           const std::vector<std::string>& allowed) {
  std::string names;
  for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
  const std::string expected = " (allowed: a comma-separated list of " + names + ")";
  if (trim(text).empty()) throw InputError("--sources: no source given" + expected);
  std::vector<std::string> sources;
  for (const auto& entry : split(text)) {
    if (entry.empty()) throw InputError("--sources: an empty entry in '" + text + "'" + expected);
    if (std::find(allowed.begin(), allowed.end(), entry) == allowed.end()) {
      throw InputError("--sources: unknown source '" + entry + "'" + expected);
    }
    if (std::find(sources.begin(), sources.end(), entry) != sources.end()) {
      throw InputError("--sources: '" + entry + "' is given twice in '" + text + "'" + expected);
    }
    sources.push_back(entry);
  }
  return sources;
}

std::vector<double> parse_scale_list(const std::string& text, double max_scale) {
  const std::string expected = " (allowed: comma-separated numbers from 0 to " +
                               format_number(max_scale) + ", e.g. 0,0.25,0.5,1,2,4)";
  if (trim(text).empty()) throw InputError("--scales: no scale given" + expected);
  std::vector<double> scales;
  for (const auto& entry : split(text)) {
    if (entry.empty()) throw InputError("--scales: an empty entry in '" + text + "'" + expected);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(entry.c_str(), &end);
    if (end != entry.c_str() + entry.size() || errno != 0 || !std::isfinite(v)) {
      throw InputError("--scales: '" + entry + "' is not a finite number" + expected);
    }
    if (v < 0) throw InputError("--scales: '" + entry + "' is below 0" + expected);
    if (v > max_scale) {
      throw InputError("--scales: '" + entry + "' is above " + format_number(max_scale) +
                       ", the largest scale the uncertainty model takes" + expected);
    }
    if (std::find(scales.begin(), scales.end(), v) != scales.end()) {
      throw InputError("--scales: '" + entry + "' is given twice in '" + text + "'" + expected);
    }
    scales.push_back(v);
  }
  return scales;
}

std::string sensitivity_csv(const SensitivityResult& result) {
  std::string csv = "source,scale,trials,median_cm,q25_cm,q75_cm,finished,engine_completed\n";
  for (const auto& cell : result.cells) {
    const DistanceSummary s = summarize(cell.evaluation);
    const auto completed = cell.engine_completed();
    csv += csv_text(cell.cell.source) + "," + format_number(cell.cell.scale) + "," +
           std::to_string(s.trials) + "," + format_number(s.median_cm) + "," +
           format_number(s.q1_cm) + "," + format_number(s.q3_cm) + "," +
           std::to_string(s.finished) + "," + (completed ? std::to_string(*completed) : "") + "\n";
  }
  return csv;
}

nlohmann::ordered_json sensitivity_json(const SensitivityResult& result,
                                        const nlohmann::ordered_json& configuration) {
  nlohmann::ordered_json j = configuration;
  nlohmann::ordered_json cells = nlohmann::ordered_json::array();
  for (const auto& cell : result.cells) {
    const DistanceSummary s = summarize(cell.evaluation);
    const auto completed = cell.engine_completed();
    nlohmann::ordered_json c = {{"source", cell.cell.source}, {"scale", cell.cell.scale},
                                {"trials", s.trials},         {"median_cm", s.median_cm},
                                {"q25_cm", s.q1_cm},          {"q75_cm", s.q3_cm},
                                {"finished", s.finished},     {"timed_out", cell.timed_out}};
    c["engine_completed"] = completed ? nlohmann::ordered_json(*completed) : nullptr;
    c["uncertainty"] = cell.uncertainty;
    nlohmann::ordered_json trials = nlohmann::ordered_json::array();
    for (const auto& t : cell.evaluation.trials) trials.push_back(playback_trial_json(t));
    c["playback_trials"] = std::move(trials);
    if (!cell.engine_trials.empty()) {
      nlohmann::ordered_json engine = nlohmann::ordered_json::array();
      for (const auto& t : cell.engine_trials) engine.push_back(engine_trial_json(t));
      c["engine_trials"] = std::move(engine);
    }
    cells.push_back(std::move(c));
  }
  j["cells"] = std::move(cells);
  return j;
}

std::string sensitivity_table(const SensitivityResult& result) {
  const bool engine = result.spec.engine.has_value();
  std::ostringstream out;
  out << std::left << std::setw(18) << "source" << std::right << std::setw(7) << "scale"
      << std::setw(12) << "median cm" << std::setw(10) << "q25 cm" << std::setw(10) << "q75 cm"
      << std::setw(10) << "finished";
  if (engine) out << std::setw(10) << "engine";
  out << "\n";
  for (const auto& cell : result.cells) {
    const DistanceSummary s = summarize(cell.evaluation);
    out << std::left << std::setw(18) << cell.cell.source << std::right << std::setw(7)
        << format_number(cell.cell.scale) << std::fixed << std::setprecision(1) << std::setw(12)
        << s.median_cm << std::setw(10) << s.q1_cm << std::setw(10) << s.q3_cm << std::defaultfloat
        << std::setw(10) << (std::to_string(s.finished) + "/" + std::to_string(s.trials));
    if (engine) {
      out << std::setw(10)
          << (std::to_string(*cell.engine_completed()) + "/" + std::to_string(s.trials));
    }
    out << "\n";
  }
  return out.str();
}

std::string sensitivity_png(const SensitivityResult& result, const std::string& subtitle) {
  std::vector<SensitivitySeries> series;
  for (const auto& cell : result.cells) {
    if (series.empty() || series.back().source != cell.cell.source) {
      series.push_back({cell.cell.source, {}, {}, {}, {}});
    }
    const DistanceSummary s = summarize(cell.evaluation);
    SensitivitySeries& line = series.back();
    line.scale.push_back(cell.cell.scale);
    line.median_cm.push_back(s.median_cm);
    line.q25_cm.push_back(s.q1_cm);
    line.q75_cm.push_back(s.q3_cm);
  }
  SensitivityFigureOptions options;
  options.subtitle = subtitle;
  options.course_cm = 100.0 * result.spec.course_m;
  FigureData figure = sensitivity_figure(series, options);
  return encode_png(figure.figure->render(), "sensitivity.png");
}

}  // namespace gaitcoach::controller
