#include "controller/study/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/study/build_info.hpp"
#include "controller/study/run_layout.hpp"
#include "controller/uses.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/figures.hpp"
#include "reports/paired.hpp"
#include "reports/report_page.hpp"
#include "reports/run_figures.hpp"
#include "robot/error.hpp"
#include "robot/io/json_file.hpp"
#include "robot/io/staging_dir.hpp"
#include "robot/joints.hpp"

namespace gaitcoach::controller {
namespace {

namespace fs = std::filesystem;

std::string text_of(const nlohmann::json& j, const char* key, const std::string& fallback = "") {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : fallback;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return out;
}

// A policy of the run as summary.json lists it, with its evaluation read back.
struct RunPolicy {
  std::string label;
  std::string name;
  std::string engine;
  std::string trained_on;
  fs::path evaluation_dir;
  Evaluation evaluation;
  nlohmann::json evaluation_json;
};

std::vector<RunPolicy> read_policies(const fs::path& run_dir, const nlohmann::json& summary) {
  const std::string source = RunLayout{run_dir}.summary().string();
  if (!summary.is_object() || !summary.contains("policies") || !summary["policies"].is_array()) {
    throw InputError(source + ": missing \"policies\" array");
  }
  if (summary["policies"].empty()) throw InputError(source + ": \"policies\" is empty");
  std::vector<RunPolicy> out;
  int index = 0;
  for (const auto& p : summary["policies"]) {
    const std::string where = source + ": policy " + std::to_string(index++);
    if (!p.is_object()) throw InputError(where + " is not an object");
    RunPolicy rp;
    rp.name = text_of(p, "name");
    rp.label = text_of(p, "label", rp.name);
    if (rp.label.empty()) throw InputError(where + " has neither a label nor a name");
    const std::string w = source + ": policy '" + rp.label + "'";
    rp.engine = text_of(p, "engine");
    rp.trained_on = text_of(p, "trained_on");
    if (p.contains("distances_cm")) {
      if (!p["distances_cm"].is_array()) throw InputError(w + ": distances_cm is not an array");
      if (p["distances_cm"].empty()) throw InputError(w + ": no trials (distances_cm is empty)");
      for (std::size_t i = 0; i < p["distances_cm"].size(); ++i) {
        const auto& d = p["distances_cm"][i];
        if (!d.is_number() || !std::isfinite(d.get<double>())) {
          throw InputError(w + ": distance " + std::to_string(i) +
                           " is not a finite number (NaN is written as null)");
        }
      }
    }
    const std::string rel = text_of(p, "evaluation", RunLayout::evaluation_relative(rp.label));
    rp.evaluation_dir = fs::path(rel).is_absolute() ? fs::path(rel) : run_dir / rel;
    if (!fs::is_regular_file(rp.evaluation_dir / "evaluation.json")) {
      throw InputError(w + ": its evaluation " + (rp.evaluation_dir / "evaluation.json").string() +
                       " is missing");
    }
    rp.evaluation_json = read_evaluation_json(rp.evaluation_dir);
    rp.evaluation =
        evaluation_from_json(rp.evaluation_json, evaluation_json_path(rp.evaluation_dir).string());
    if (rp.evaluation.trials.empty()) {
      throw InputError((rp.evaluation_dir / "evaluation.json").string() +
                       ": the evaluation has no trials");
    }
    if (rp.name.empty()) rp.name = rp.evaluation.policy;
    if (rp.engine.empty()) rp.engine = rp.evaluation.engine;
    // The report draws what the evaluation holds; a summary that disagrees is a stale run.
    if (p.contains("distances_cm") && p["distances_cm"].size() != rp.evaluation.trials.size()) {
      throw InputError(w + ": summary.json lists " + std::to_string(p["distances_cm"].size()) +
                       " distances but " + rp.evaluation_dir.string() + " holds " +
                       std::to_string(rp.evaluation.trials.size()) + " trials");
    }
    out.push_back(std::move(rp));
  }
  return out;
}

// Rows [first, last] of a table whose time lies in [t0, t1].
std::pair<std::size_t, std::size_t> time_window(const std::vector<double>& time_s, double t0,
                                                double t1) {
  std::size_t a = 0;
  while (a < time_s.size() && time_s[a] < t0) ++a;
  std::size_t b = a;
  while (b < time_s.size() && time_s[b] <= t1) ++b;
  return {a, b};
}

std::vector<double> slice(const std::vector<double>& v, std::pair<std::size_t, std::size_t> w) {
  return std::vector<double>(v.begin() + static_cast<long>(w.first),
                             v.begin() + static_cast<long>(w.second));
}

// A walk recording's trials as its summary.json lists them.
struct WalkTrial {
  fs::path file;
  std::uint64_t seed = 0;
  bool fell = false;
  bool completed = false;
};

std::vector<WalkTrial> walk_trials(const fs::path& dir) {
  std::vector<WalkTrial> out;
  const fs::path summary = dir / "summary.json";
  if (!fs::is_regular_file(summary)) return out;
  const nlohmann::json j = read_json_file(summary);
  if (!j.contains("trials") || !j["trials"].is_array()) return out;
  for (const auto& t : j["trials"]) {
    WalkTrial w;
    w.file = dir / text_of(t, "file");
    if (!t.contains("file") || !fs::is_regular_file(w.file)) continue;
    w.seed = t.value("seed", std::uint64_t{0});
    w.fell = t.value("fell", false);
    w.completed = t.value("completed", false);
    out.push_back(w);
  }
  return out;
}

const std::string kPaperFigures = "The papers' figures";
const std::string kBeyond = "Beyond the papers";
const std::string kFilms = "Filmstrips of the worst and best trials";

class ReportBuilder {
 public:
  ReportBuilder(const fs::path& run_dir, const fs::path& dir, const RunReportOptions& options)
      : run_(run_dir), dir_(dir), options_(options) {}

  ReportPage page;

  void add(FigureData data, const std::string& file, const std::string& section,
           const std::string& title, const std::string& caption) {
    const FigureFiles files = write_figure(data, dir_ / file);
    ReportFigure f;
    f.section = section;
    f.title = title;
    f.png = files.png.filename();
    f.caption = caption;
    f.links.push_back({"the plotted data (CSV)", files.csv.filename()});
    page.figures.push_back(std::move(f));
  }
  void note(const std::string& s) { page.notes.push_back(s); }

  const fs::path& run() const { return run_; }
  const fs::path& dir() const { return dir_; }
  const RunReportOptions& options() const { return options_; }

 private:
  fs::path run_;
  fs::path dir_;
  const RunReportOptions& options_;
};

std::string shown_path(const fs::path& p, const fs::path& base) {
  const fs::path r = p.lexically_relative(base);
  return r.empty() || r.native().rfind("..", 0) == 0 ? p.string() : r.string();
}

fs::path preferred_cycle(const fs::path& run_dir) {
  const RunLayout layout{run_dir};
  for (const char* name : {"zmp", "sine"}) {
    if (fs::is_regular_file(layout.cycle(name) / "sensor_model.csv")) return layout.cycle(name);
  }
  if (fs::is_directory(layout.cycles())) {
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(layout.cycles())) {
      if (fs::is_regular_file(e.path() / "sensor_model.csv")) dirs.push_back(e.path());
    }
    std::sort(dirs.begin(), dirs.end());
    if (!dirs.empty()) return dirs.front();
  }
  return {};
}

void sensor_model(ReportBuilder& b) {
  const fs::path dir = preferred_cycle(b.run());
  if (dir.empty()) {
    b.note("Sensor model: the run has no cycles/*/sensor_model.csv.");
    return;
  }
  const CycleDirectory cycle = load_cycle_directory(dir);
  std::vector<double> timestep;
  for (int t = 0; t < cycle.sensors.T(); ++t) timestep.push_back(t);
  struct Pick {
    SensorChannel channel;
    const char* name;
    const char* unit;
  };
  const Pick picks[] = {{kAccX, "AccX", "m/s^2"},   {kAccY, "AccY", "m/s^2"},
                        {kGyroX, "GyroX", "rad/s"}, {kGyroY, "GyroY", "rad/s"},
                        {kAngleX, "AngleX", "rad"}, {kAngleY, "AngleY", "rad"}};
  std::vector<SensorSeries> series;
  for (const auto& p : picks) {
    SensorSeries s;
    s.name = p.name;
    s.unit = p.unit;
    for (int t = 0; t < cycle.sensors.T(); ++t) {
      s.mean.push_back(cycle.sensors.mean[t][p.channel]);
      s.sigma.push_back(cycle.sensors.sigma[t][p.channel]);
    }
    series.push_back(std::move(s));
  }
  SensorModelFigureOptions o;
  o.title = "Sensor model over the walk cycle (" + dir.filename().string() + ")";
  o.x_label = "walk cycle timestep (" + fixed(cycle.cycle.timestep_s * 1000.0, 0) + " ms)";
  b.add(sensor_model_figure(timestep, series, o), "sensor_model.png", kPaperFigures,
        "Sensor model over the walk cycle (the RoboCup paper's Fig. 2)",
        "Mean (line) and mean -/+ 3 sigma (band) of six sensors at each of the T = " +
            std::to_string(cycle.sensors.T()) + " timesteps of the captured walk cycle " +
            shown_path(dir, b.run()) +
            ", fitted on stable walking. The anomaly gate applies a "
            "correction only when a reading leaves this band.");
}

struct WalkSample {
  std::vector<TrialRecord> records;
  WalkTrial trial;
  fs::path dir;
};

std::optional<WalkSample> stable_walk(const fs::path& run_dir) {
  for (const char* engine : {"zmp", "sine"}) {
    const fs::path dir = RunLayout{run_dir}.walks(engine);
    for (const auto& t : walk_trials(dir)) {
      if (!t.completed || t.fell) continue;
      return WalkSample{read_trial_csv(t.file, TrialCsv::kWalk), t, dir};
    }
  }
  return std::nullopt;
}

void joint_tracking(ReportBuilder& b, const std::optional<WalkSample>& walk) {
  const std::string& joint = b.options().joint;
  if (!walk) {
    b.note("Joint command vs actual: the run has no completed walk recording in walks/.");
    return;
  }
  const std::optional<Joint> j = joint_by_name(joint);
  if (!j)
    throw InputError("report: no joint named '" + joint + "' for the command-vs-actual figure");
  std::vector<double> time, cmd, pos;
  for (const TrialRecord& r : walk->records) {
    time.push_back(r.time_s);
    cmd.push_back(r.command ? r.command->position_rad[*j] : NAN);
    pos.push_back(r.measured_rad[*j]);
  }
  const double mid = time.empty() ? 0.0 : time.back() / 2.0;
  const double t0 = std::max(0.0, mid - b.options().joint_window_s / 2.0);
  const auto w = time_window(time, t0, t0 + b.options().joint_window_s);
  if (w.second - w.first < 2) {
    b.note("Joint command vs actual: " + walk->trial.file.string() + " is too short.");
    return;
  }
  JointTrace trace{joint, slice(time, w), slice(cmd, w), slice(pos, w)};
  b.add(joint_tracking_figure(
            trace, joint + ": command vs actual, " + shown_path(walk->trial.file, b.run())),
        "joint_tracking.png", kPaperFigures,
        "Joint command vs actual trajectory (the RoboCup paper's Fig. 3)",
        "The " + joint +
            " command written each control cycle (circles) and the position its "
            "encoder measured (triangles), and below their difference, over " +
            fixed(trace.time_s.back() - trace.time_s.front(), 1) + " s of the walk recording " +
            shown_path(walk->trial.file, b.run()) + " (seed " + std::to_string(walk->trial.seed) +
            "). The paper puts such error down to the robot's weight on the stance ankle; the "
            "servo's one control cycle of latency shows as a lag.");
}

// Whether an evaluation's trial file was recorded with the sensors (in full).
bool has_accelerometer(const CsvTable& t) {
  return t.find_column("acc_x_mps2") && t.find_column("acc_y_mps2") && t.find_column("time_s");
}

std::vector<double> record_times(const std::vector<TrialRecord>& records) {
  std::vector<double> time;
  for (const TrialRecord& r : records) time.push_back(r.time_s);
  return time;
}

AccelerometerTrace acc_trace(const std::vector<TrialRecord>& records, double t0, double t1,
                             const std::string& title) {
  const auto time = record_times(records);
  std::vector<double> acc_x, acc_y;
  for (const TrialRecord& r : records) {
    acc_x.push_back(r.sensors[kAccX]);
    acc_y.push_back(r.sensors[kAccY]);
  }
  const auto w = time_window(time, t0, t1);
  AccelerometerTrace a;
  a.title = title;
  a.time_s = slice(time, w);
  a.acc_x_mps2 = slice(acc_x, w);
  a.acc_y_mps2 = slice(acc_y, w);
  // The evaluation's last row (the fall) carries no command; keep only finite samples.
  AccelerometerTrace clean;
  clean.title = title;
  for (std::size_t i = 0; i < a.time_s.size(); ++i) {
    if (std::isfinite(a.acc_x_mps2[i]) && std::isfinite(a.acc_y_mps2[i])) {
      clean.time_s.push_back(a.time_s[i]);
      clean.acc_x_mps2.push_back(a.acc_x_mps2[i]);
      clean.acc_y_mps2.push_back(a.acc_y_mps2[i]);
    }
  }
  return clean;
}

// A record that ends in a fall, with its sensors, and where it came from.
struct FallRecord {
  std::vector<TrialRecord> records;
  std::string source;
};

void accelerometer(ReportBuilder& b, const std::optional<WalkSample>& walk,
                   const std::optional<FallRecord>& fall) {
  const double window = b.options().window_s;
  std::vector<AccelerometerTrace> traces;
  std::string caption =
      "Raw accelerometer readings AccX (forward) and AccY (left), the sensors the papers' "
      "correction policy reads. ";
  if (walk) {
    const auto time = record_times(walk->records);
    const double mid = time.empty() ? 0.0 : time.back() / 2.0;
    const double t0 = std::max(0.0, mid - window / 2.0);
    traces.push_back(acc_trace(walk->records, t0, t0 + window, "a) stable walk"));
    caption += "a) " + fixed(window, 0) + " s of a walk that did not fall: the walk recording " +
               shown_path(walk->trial.file, b.run()) + " (seed " +
               std::to_string(walk->trial.seed) + "), the engine walking. ";
  }
  if (fall) {
    const auto time = record_times(fall->records);
    const double end = time.empty() ? 0.0 : time.back();
    traces.push_back(
        acc_trace(fall->records, std::max(0.0, end - window), end, "b) starts losing balance"));
    caption += "b) the last " + fixed(window, 0) + " s before a fall: " + fall->source + ".";
  }
  for (auto it = traces.begin(); it != traces.end();) {
    it = it->time_s.size() < 2 ? traces.erase(it) : it + 1;
  }
  if (traces.size() < 2) {
    b.note(std::string("Accelerometer traces: ") +
           (traces.empty() ? "no recording with accelerometer columns"
                           : "no recording of a fall with accelerometer columns (the film of a "
                             "fallen trial provides one when the report can re-simulate)") +
           "; the figure needs a stable walk and a fall.");
    return;
  }
  b.add(accelerometer_figure(traces, "Accelerometer readings"), "accelerometer.png", kPaperFigures,
        "Accelerometer: a stable walk and one losing its balance (Fig. 4)", caption);
}

void distance(ReportBuilder& b, const std::vector<RunPolicy>& policies) {
  std::vector<Evaluation> evaluations;
  for (const auto& p : policies) evaluations.push_back(p.evaluation);
  DistanceFigureOptions o;
  o.title = "Distance before falling";
  std::string caption =
      "One box per evaluation, in the policy's colour: the line in the box is the median, the "
      "box spans the 25th to 75th percentile, the whiskers reach the minimum and the maximum "
      "(as in the papers' Figs. 5 and 9 and the AAMAS paper's Fig. 3). The dashed line is the "
      "course end; a trial that reaches it stops there. Evaluations: ";
  for (std::size_t i = 0; i < policies.size(); ++i) {
    caption += (i ? ", " : "") + policies[i].label + " (" +
               std::to_string(policies[i].evaluation.trials.size()) + " trials)";
  }
  b.add(distance_figure(evaluations, o), "distance.png", kPaperFigures,
        "Distance before falling per policy (Figs. 5 and 9; AAMAS Fig. 3)", caption + ".");
}

void hip_roll(ReportBuilder& b) {
  bool any = false;
  const RunLayout layout{b.run()};
  if (fs::is_directory(layout.cycles())) {
    std::vector<fs::path> advised;
    for (const auto& e : fs::directory_iterator(layout.cycles())) {
      const std::string name = e.path().filename().string();
      const std::string suffix = "-advised";
      if (name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        advised.push_back(e.path());
      }
    }
    std::sort(advised.begin(), advised.end());
    for (const auto& a : advised) {
      const std::string name = a.filename().string();
      const fs::path initial = layout.cycle(name.substr(0, name.size() - 8));
      if (!fs::is_directory(initial)) continue;
      const CycleDirectory ci = load_cycle_directory(initial);
      const CycleDirectory ca = load_cycle_directory(a);
      HipRollCycles h;
      for (int t = 0; t < ci.cycle.T(); ++t) {
        h.initial_timestep.push_back(t);
        h.initial_left_rad.push_back(ci.cycle.commands[t][Joint::LHipRoll]);
        h.initial_right_rad.push_back(ci.cycle.commands[t][Joint::RHipRoll]);
      }
      for (int t = 0; t < ca.cycle.T(); ++t) {
        h.advised_timestep.push_back(t);
        h.advised_left_rad.push_back(ca.cycle.commands[t][Joint::LHipRoll]);
        h.advised_right_rad.push_back(ca.cycle.commands[t][Joint::RHipRoll]);
      }
      b.add(hip_roll_figure(h, "Hip roll commands: initial and advised"),
            "hip_roll_" + file_safe(name) + ".png", kPaperFigures,
            "Initial vs advised hip roll commands (Fig. 6)",
            "The LHipRoll and RHipRoll commands over one walk cycle, which make the lateral "
            "swing: the captured cycle " +
                shown_path(initial, b.run()) + " (initial) and " + shown_path(a, b.run()) +
                " after the teacher's kept advice.");
      any = true;
    }
  }
  if (!any) b.note("Initial vs advised hip roll: the run has no cycles/*-advised cycle yet.");
}

int cycle_length_for_demos(const fs::path& run_dir, const CsvTable& demos) {
  const RunLayout layout{run_dir};
  const fs::path demo_json = layout.demos("zmp") / "demo.json";
  std::vector<fs::path> candidates;
  if (fs::is_regular_file(demo_json)) {
    const nlohmann::json j = read_json_file(demo_json);
    const std::string c = text_of(j, "cycle_dir");
    if (!c.empty()) {
      candidates.push_back(fs::path(c).is_absolute() ? fs::path(c) : layout.demos("zmp") / c);
      candidates.push_back(c);
    }
  }
  candidates.push_back(layout.cycle("zmp-advised"));
  candidates.push_back(layout.cycle("zmp"));
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c / "cycle.json")) {
      const nlohmann::json j = read_json_file(c / "cycle.json");
      if (j.contains("T") && j["T"].is_number_integer() && j["T"].get<int>() > 0) return j["T"];
    }
  }
  double max_t = 0.0;
  for (double t : demos.column_values("t")) max_t = std::max(max_t, t);
  return static_cast<int>(max_t) + 1;
}

void demonstrations(ReportBuilder& b) {
  const fs::path file = RunLayout{b.run()}.demos("zmp") / "demonstrations.csv";
  if (!fs::is_regular_file(file)) {
    b.note("Demonstration set: the run has no demos/zmp/demonstrations.csv yet.");
    return;
  }
  // time_to_fall_s is "inf" for runs that did not fall; every column drawn is checked below.
  const CsvTable t = read_csv(file, true);
  DemonstrationPoints p;
  p.T = cycle_length_for_demos(b.run(), t);
  p.t = t.column_values("t");
  p.acc_x_mps2 = t.column_values("acc_x_mps2");
  p.acc_y_mps2 = t.column_values("acc_y_mps2");
  p.left_x_mm = t.column_values("left_x_mm");
  p.left_y_mm = t.column_values("left_y_mm");
  p.right_x_mm = t.column_values("right_x_mm");
  p.right_y_mm = t.column_values("right_y_mm");
  if (p.t.empty()) {
    b.note("Demonstration set: demos/zmp/demonstrations.csv holds no points.");
    return;
  }
  constexpr std::size_t kMax = 20000;
  b.add(demonstration_figure(p, "Demonstration set: corrections against sensor readings", kMax),
        "demonstrations.png", kBeyond, "The demonstration set",
        "Each of the teacher's foot corrections (mm) against the smoothed accelerometer reading "
        "on its axis when it was given, coloured by the quarter of the walk cycle (T = " +
            std::to_string(p.T) + ") it fell in: " + std::to_string(p.t.size()) +
            " points from demos/zmp/demonstrations.csv" +
            (p.t.size() > kMax
                 ? ", thinned to every " + std::to_string((p.t.size() + kMax - 1) / kMax) + "th"
                 : "") +
            ".");
}

void advice_rounds(ReportBuilder& b, double course_cm) {
  const fs::path file = RunLayout{b.run()}.advice();
  if (!fs::is_regular_file(file)) {
    b.note("Advice rounds: the run has no advice/advice.json yet.");
    return;
  }
  const nlohmann::json j = read_json_file(file);
  const nlohmann::json& list = j.is_object() && j.contains("rounds") ? j["rounds"] : j;
  if (!list.is_array()) throw InputError(file.string() + ": expected an array of rounds");
  std::vector<AdviceRoundPoint> rounds;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& r = list[i];
    const std::string where = file.string() + ": round " + std::to_string(i);
    if (!r.is_object()) throw InputError(where + " is not an object");
    AdviceRoundPoint a;
    a.round = r.contains("round") ? json_whole_number<int>(r["round"], "round", where)
                                  : static_cast<int>(i);
    const nlohmann::json& advice =
        r.contains("advice") && r["advice"].is_object() ? r["advice"] : r;
    a.op = text_of(advice, "operator");
    a.unit = text_of(advice, "unit");
    if (advice.contains("value") && advice["value"].is_number()) a.value = advice["value"];
    bool found = false;
    for (const char* key : {"median_cm", "median_distance_cm", "distance_median_cm"}) {
      if (r.contains(key)) {
        if (!r[key].is_number()) {
          throw InputError(where + ": " + key + " is not a number (NaN is written as null)");
        }
        a.median_cm = r[key];
        found = true;
        break;
      }
    }
    if (!found) throw InputError(where + ": missing the median distance (median_cm)");
    a.kept = r.value("kept", false);
    rounds.push_back(a);
  }
  if (rounds.empty()) {
    b.note("Advice rounds: advice/advice.json lists no rounds.");
    return;
  }
  b.add(advice_rounds_figure(rounds, "Advice rounds", course_cm), "advice_rounds.png", kBeyond,
        "The advice rounds of phase 2",
        "Median distance before falling of each round's trials, with the advice tried in that "
        "round (operator and value) beside its point: kept advice (filled circles, joined) "
        "became the walk cycle the next round starts from, rejected advice (crosses) did not "
        "help. From advice/advice.json.");
}

void torso_paths(ReportBuilder& b, const std::vector<RunPolicy>& policies) {
  for (const auto& p : policies) {
    std::vector<TorsoPath> paths;
    for (std::size_t i = 0; i < p.evaluation.trials.size(); ++i) {
      const fs::path file = p.evaluation_dir / "trials" / trial_csv_name(i);
      if (!fs::is_regular_file(file)) continue;
      // Recorded with path or in full: the path's columns are in both.
      const std::vector<TrialRecord> records = read_trial_csv(file, TrialCsv::kPath);
      std::vector<double> time, x, y;
      for (const TrialRecord& r : records) {
        time.push_back(r.time_s);
        x.push_back(r.seen->torso_position_m.x());
        y.push_back(r.seen->torso_position_m.y());
      }
      TorsoPath path;
      path.index = static_cast<int>(i);
      path.seed = p.evaluation.trials[i].seed;
      path.fell = p.evaluation.trials[i].fell;
      for (std::size_t k = 0; k < time.size(); ++k) {
        if (!std::isfinite(time[k]) || !std::isfinite(x[k]) || !std::isfinite(y[k])) {
          throw InputError(file.string() + ": line " + std::to_string(k + 2) +
                           ": the torso position is not a finite number");
        }
        path.time_s.push_back(time[k]);
        path.x_cm.push_back(100.0 * (x[k] - x.front()));
        path.y_cm.push_back(100.0 * (y[k] - y.front()));
      }
      if (!path.time_s.empty()) paths.push_back(std::move(path));
    }
    if (paths.empty()) {
      b.note("Torso paths of " + p.label + ": " + shown_path(p.evaluation_dir, b.run()) +
             "/trials/ holds no trial recordings.");
      continue;
    }
    int fell = 0;
    for (const auto& t : paths) fell += t.fell ? 1 : 0;
    b.add(torso_path_figure(p.name, paths, p.evaluation.course_cm,
                            "Torso path on the floor: " + p.label),
          "torso_path_" + file_safe(p.label) + ".png", kBeyond, "Torso paths: " + p.label,
          "Seen from above: the torso's ground-truth path of each of the " +
              std::to_string(paths.size()) + " trials of " + p.label +
              " (forward along the course against sideways, the lateral axis stretched), from "
              "the start, sampled every 5 control cycles. " +
              (fell == 0 ? std::string("None fell; circles mark where each trial ended.")
                         : "Crosses mark where a trial fell (" + std::to_string(fell) + " of " +
                               std::to_string(paths.size()) + "), labelled with the trial's index" +
                               (fell < static_cast<int>(paths.size())
                                    ? "; circles the end of a trial that did not."
                                    : ".")));
  }
}

struct Film {
  const RunPolicy* policy;
  int index;
  std::string which;  // "worst", "best", "only"
};

std::optional<FallRecord> films(ReportBuilder& b, const std::vector<RunPolicy>& policies) {
  std::optional<FallRecord> fall;
  if (!b.options().filmer) {
    b.note(
        "Filmstrips: this report was drawn without the simulation to re-run trials "
        "(`gaitcoach report --run` draws them; `gaitcoach film` films any trial).");
    return fall;
  }
  double worst_fall_cm = 1e300;
  for (const auto& p : policies) {
    const auto& trials = p.evaluation.trials;
    int worst = 0, best = 0;
    for (int i = 0; i < static_cast<int>(trials.size()); ++i) {
      if (trials[i].distance_cm < trials[worst].distance_cm) worst = i;
      if (trials[i].distance_cm > trials[best].distance_cm) best = i;
    }
    std::vector<Film> wanted;
    if (trials[worst].distance_cm == trials[best].distance_cm) {
      wanted.push_back({&p, worst, "only"});
    } else {
      wanted = {{&p, worst, "worst"}, {&p, best, "best"}};
    }
    const double dt = p.evaluation_json.value("control_dt_s", 0.02);
    for (const auto& f : wanted) {
      const TrialResult& r = trials[static_cast<std::size_t>(f.index)];
      const long cycles = static_cast<long>(std::ceil(r.time_s / (dt > 0 ? dt : 0.02)));
      const int every = std::max<int>(b.options().film_every_cycles,
                                      static_cast<int>((cycles + b.options().max_film_frames - 1) /
                                                       std::max(1, b.options().max_film_frames)));
      FilmRequest req;
      req.evaluation_dir = p.evaluation_dir;
      req.trial_index = f.index;
      req.every_cycles = every;
      const std::string file = "film_" + file_safe(p.label) + "_" + f.which + "_trial_" +
                               std::to_string(f.index) + ".png";
      req.png = b.dir() / file;
      const std::string role =
          f.which == "only" ? "all trials walked the same distance" : "its " + f.which + " trial";
      req.title = p.label + ", trial " + std::to_string(f.index) + ": " + role;
      FilmOutcome out;
      try {
        out = b.options().filmer(req);
      } catch (const InputError& e) {
        // The numbers and figures of the run stand without the film; say why it is missing.
        b.note("Filmstrip of " + p.label + " trial " + std::to_string(f.index) +
               ": could not re-simulate it (" + e.what() + ").");
        continue;
      }
      std::string caption =
          "Trial " + std::to_string(f.index) + " (seed " + std::to_string(r.seed) + ") of " +
          p.label + " (" + role + "): " + fixed(r.distance_cm, 1) + " cm in " + fixed(r.time_s, 1) +
          " s, " + (r.fell ? "fell " + to_string(r.fall_direction) : std::string("did not fall")) +
          ". Re-simulated from its seed and drawn every " + std::to_string(every) +
          " control cycles (" + fixed(every * dt, 2) +
          " s) up to its end: the robot's "
          "collision shapes from the side (left of each pair) and from the front (right), the "
          "floor grid every 10 cm.";
      if (std::abs(out.distance_cm - r.distance_cm) > 0.05) {
        caption += " Note: the re-simulation walked " + fixed(out.distance_cm, 1) +
                   " cm, not the recorded " + fixed(r.distance_cm, 1) +
                   " cm; the run was made with another binary or configuration.";
      }
      ReportFigure fig;
      fig.section = kFilms;
      fig.title = p.label + ": " +
                  (f.which == "only" ? "trial " + std::to_string(f.index) : f.which + " trial");
      fig.png = file;
      fig.caption = caption;
      b.page.figures.push_back(std::move(fig));
      if (out.fell && out.distance_cm < worst_fall_cm) {
        worst_fall_cm = out.distance_cm;
        fall = FallRecord{out.record, "trial " + std::to_string(f.index) + " (seed " +
                                          std::to_string(r.seed) + ") of " + p.label +
                                          ", re-simulated for its filmstrip"};
      }
    }
  }
  return fall;
}

// A fall with accelerometer columns from what the run recorded: an evaluation trial recorded in
// full, else a walk recording that fell.
std::optional<FallRecord> recorded_fall(const fs::path& run_dir,
                                        const std::vector<RunPolicy>& policies) {
  for (const auto& p : policies) {
    for (std::size_t i = 0; i < p.evaluation.trials.size(); ++i) {
      if (!p.evaluation.trials[i].fell) continue;
      const fs::path file = p.evaluation_dir / "trials" / trial_csv_name(i);
      if (!fs::is_regular_file(file)) continue;
      if (has_accelerometer(read_csv(file, true))) {
        return FallRecord{read_trial_csv(file, TrialCsv::kFull),
                          "the evaluation trial " + shown_path(file, run_dir)};
      }
    }
  }
  for (const char* engine : {"zmp", "sine"}) {
    for (const auto& w : walk_trials(RunLayout{run_dir}.walks(engine))) {
      if (w.fell) {
        return FallRecord{read_trial_csv(w.file, TrialCsv::kWalk),
                          "the walk recording " + shown_path(w.file, run_dir)};
      }
    }
  }
  return std::nullopt;
}

// Resamples of the bootstrap interval of each comparison's median difference (seeded: the same
// interval on every run).
constexpr int kBootstrapResamples = 2000;

// Each policy against the playback it changes: a corrective policy against the open-loop or
// advised playback of the cycle it ran on, the advised walk against its engine's open-loop
// cycle. A pair that cannot be compared is named in the page's notes.
void paired_comparisons(ReportPage& page, const std::vector<RunPolicy>& policies) {
  auto playback = [](const RunPolicy& p) { return p.name == "open-loop" || p.name == "advised"; };
  auto same_cycle = [](const RunPolicy& a, const RunPolicy& b) {
    return !a.evaluation.cycle.empty() && fs::path(a.evaluation.cycle).lexically_normal() ==
                                              fs::path(b.evaluation.cycle).lexically_normal();
  };
  for (const auto& p : policies) {
    const RunPolicy* baseline = nullptr;
    for (const auto& q : policies) {
      if (&q == &p || !playback(q)) continue;
      const bool fits = p.name == "advised" ? q.name == "open-loop" && q.engine == p.engine
                                            : !playback(p) && same_cycle(p, q);
      if (fits) {
        baseline = &q;
        break;
      }
    }
    if (!baseline) continue;
    if (const auto why = pairing_mismatch({baseline->evaluation_json, p.evaluation_json},
                                          {baseline->label, p.label})) {
      page.notes.push_back("trial by trial: " + p.label + " against " + baseline->label +
                           " left out: " + *why);
      continue;
    }
    try {
      const PairedComparison c = compare_paired(baseline->evaluation.trials, p.evaluation.trials,
                                                kDefaultTieCm, p.evaluation.course_cm);
      page.comparisons.push_back(
          {p.label, baseline->label, c, bootstrap_median_difference(c, kBootstrapResamples)});
    } catch (const InputError& e) {
      page.notes.push_back("trial by trial: " + p.label + " against " + baseline->label +
                           " left out: " + e.what());
    }
  }
}

}  // namespace

RunReport write_run_report(const fs::path& run_dir, const fs::path& out_dir,
                           const RunReportOptions& options) {
  if (!fs::is_directory(run_dir)) {
    throw InputError("run folder '" + run_dir.string() + "' does not exist");
  }
  const RunLayout layout{run_dir};
  if (!fs::is_regular_file(layout.summary())) {
    throw InputError("run folder '" + run_dir.string() +
                     "' has no summary.json (not a `gaitcoach pipeline` run?)");
  }
  if (!(options.window_s > 0.0) || !std::isfinite(options.window_s) ||
      !(options.joint_window_s > 0.0) || !std::isfinite(options.joint_window_s)) {
    throw InputError("report: the window of the time-series figures must be positive");
  }
  const nlohmann::json summary = read_json_file(layout.summary());
  const std::vector<RunPolicy> policies = read_policies(run_dir, summary);
  const double course_cm = summary.value("course_cm", policies.front().evaluation.course_cm);

  StagingDir staging(out_dir);
  ReportBuilder b(run_dir, staging.path(), options);
  ReportPage& page = b.page;
  page.title = "gaitcoach stability report";
  page.run_dir = run_dir.string();
  page.version = version();
  page.commit = git_commit();
  page.course_cm = course_cm;
  for (const auto& p : policies) {
    ReportPolicyRow row;
    row.label = p.label;
    row.policy = p.name;
    row.engine = p.engine;
    row.trained_on = p.trained_on;
    row.summary = summarize(p.evaluation);
    row.paper = paper_result(p.name);
    std::vector<double> distances;
    for (const auto& t : p.evaluation.trials) distances.push_back(t.distance_cm);
    row.median = median_interval(distances);
    row.finished = proportion_interval(row.summary.finished, row.summary.trials);
    page.policies.push_back(row);
  }
  paired_comparisons(page, policies);
  auto config = [&](const std::string& k, const std::string& v) {
    page.configuration.emplace_back(k, v);
  };
  config("run folder", run_dir.string());
  config("seed", summary.contains("seed") ? summary["seed"].dump() : "-");
  config("course", fixed(course_cm, 1) + " cm");
  config("quick run",
         summary.value("quick", false) ? "yes (a smoke run: few trials, short course)" : "no");
  config("uncertainty", text_of(summary, "uncertainty", policies.front().evaluation.uncertainty));
  // A run made before the engines were named ran on Bullet.
  config("physics engine", text_of(summary, "physics", "bullet"));
  // The simulator's settings; a run made before they were recorded used the defaults.
  const auto number_or = [&](const char* key, double fallback) {
    return summary.contains(key) && summary[key].is_number() ? summary[key].get<double>()
                                                             : fallback;
  };
  config("simulation",
         "physics step " + fixed(1000.0 * number_or("physics_dt_s", 0.001), 1) +
             " ms, control cycle " + fixed(1000.0 * number_or("control_dt_s", 0.02), 1) +
             " ms, servo damping " + text_of(summary, "servo_damping", "explicit") + ", " +
             std::to_string(static_cast<int>(number_or("solver_iterations", 10))) +
             " solver iterations");
  std::string trials;
  for (const auto& p : policies) {
    trials += (trials.empty() ? "" : ", ") + p.label + " " +
              std::to_string(p.evaluation.trials.size()) + " (seeds from " +
              std::to_string(p.evaluation.seed) + ")";
  }
  config("evaluation trials", trials);
  config("run made by", "gaitcoach " + text_of(summary, "gaitcoach", "?") + ", commit " +
                            text_of(summary, "commit", "?"));

  const std::optional<WalkSample> walk = stable_walk(run_dir);
  distance(b, policies);
  sensor_model(b);
  joint_tracking(b, walk);
  std::optional<FallRecord> fall = recorded_fall(run_dir, policies);
  // Films come before the accelerometer figure: a filmed fall brings its sensors.
  std::optional<FallRecord> filmed = films(b, policies);
  if (!fall) fall = std::move(filmed);
  accelerometer(b, walk, fall);
  hip_roll(b);
  demonstrations(b);
  advice_rounds(b, course_cm);
  torso_paths(b, policies);

  // The page lists the figures in section order: the papers', then beyond, then the films.
  std::stable_sort(page.figures.begin(), page.figures.end(),
                   [](const ReportFigure& a, const ReportFigure& c) {
                     auto rank = [](const std::string& s) {
                       return s == kPaperFigures ? 0 : s == kBeyond ? 1 : 2;
                     };
                     return rank(a.section) < rank(c.section);
                   });
  write_report_page(staging.path(), page);
  RunReport out;
  for (const auto& f : page.figures) out.figures.push_back(f.png);
  out.notes = page.notes;
  staging.commit();
  out.dir = staging.final_path();
  out.index_html = out.dir / "index.html";
  return out;
}

}  // namespace gaitcoach::controller
