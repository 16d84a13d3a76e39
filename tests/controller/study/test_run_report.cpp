// The report of a pipeline run, over a small synthetic run folder: what the page lists is what
// the folder holds, each figure's CSV is its data, and bad runs leave no report behind.
#include "controller/study/run_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/walk_cycle.hpp"
#include "controller/loop/trial_record.hpp"
#include "reports/evaluation_io.hpp"
#include "reports/paired.hpp"
#include "reports/stats.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kCourseCm = 200.0;

// A walk recording of `rows` cycles; accelerometer swinging, wider when `falls`.
std::vector<TrialRecord> walk_records(int rows, bool falls) {
  std::vector<TrialRecord> records;
  for (int i = 0; i < rows; ++i) {
    SensorFrame f;
    f.time_s = 0.02 * i;
    const double grow = falls ? 1.0 + 4.0 * i / rows : 1.0;
    f.accelerometer_mps2 = {0.3 * grow * std::sin(0.3 * i), 0.5 * grow * std::cos(0.15 * i), 9.81};
    f.joint_position_rad[LAnkleRoll] = 0.05 * std::sin(0.15 * i - 0.2);
    TrialRecord r;
    r.cycle = i;
    r.time_s = f.time_s;
    r.phase = 0.0;
    r.command.emplace();
    r.command->position_rad[LAnkleRoll] = 0.05 * std::sin(0.15 * i);
    r.measured_rad = f.joint_position_rad;
    r.sensors = sensor_channels(f);
    Observation o;
    o.torso_position_m = {0.002 * i, 0.0, 0.3};
    r.seen = o;
    records.push_back(r);
  }
  return records;
}

Evaluation evaluation(const std::vector<double>& distances) {
  Evaluation e;
  e.policy = "open-loop";
  e.engine = "zmp";
  e.cycle = "cycles/zmp";
  e.course_cm = kCourseCm;
  e.seed = 1001;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    TrialResult t;
    t.seed = 1001 + i;
    t.distance_cm = distances[i];
    t.fell = distances[i] < kCourseCm;
    t.time_s = distances[i] / 10.0;
    t.fall_direction = t.fell ? FallDirection::kLeft : FallDirection::kNone;
    e.trials.push_back(t);
  }
  return e;
}

void write_json(const fs::path& path, const nlohmann::json& j) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << j.dump(2);
}

// A run folder as `gaitcoach pipeline --quick` writes one, with one policy.
fs::path make_run(const std::string& name,
                  const std::vector<double>& distances = {50.0, 120.0, 200.0}) {
  const fs::path run = testing::temp_dir(name) / "run";
  const Evaluation e = evaluation(distances);
  const fs::path eval_dir = run / "evaluations" / "zmp-open-loop";
  write_evaluation(eval_dir, e, {{"label", "zmp-open-loop"}});
  for (std::size_t i = 0; i < distances.size(); ++i) {
    CsvTable t;
    t.columns = {"time_s",          "t",
                 "torso_x_m",       "torso_y_m",
                 "torso_z_m",       "torso_roll_rad",
                 "torso_pitch_rad", "torso_yaw_rad"};
    for (int k = 0; k <= 10; ++k) {
      t.rows.push_back({0.1 * k, static_cast<double>(k), 0.1 + distances[i] / 1000.0 * k,
                        0.002 * k * (i + 1), 0.3, 0.0, 0.0, 0.0});
    }
    char file[32];
    std::snprintf(file, sizeof file, "trial_%03zu.csv", i);
    write_csv(eval_dir / "trials" / file, t);
  }
  CycleDirectory cycle;
  cycle.cycle = testing::synthetic_walk_cycle(24);
  cycle.sensors = testing::synthetic_sensor_model(24, 0.1);
  cycle.info = {{"engine", "zmp"}};
  save_cycle_directory(run / "cycles" / "zmp", cycle);
  CycleDirectory advised = cycle;
  for (auto& q : advised.cycle.commands) {
    q[LHipRoll] *= 0.5;
    q[RHipRoll] *= 0.5;
  }
  save_cycle_directory(run / "cycles" / "zmp-advised", advised);
  write_trial_csv(run / "walks" / "zmp" / "trial_000.csv", walk_records(400, false),
                  TrialCsv::kWalk);
  write_trial_csv(run / "walks" / "zmp" / "trial_001.csv", walk_records(300, true),
                  TrialCsv::kWalk);
  write_json(run / "walks" / "zmp" / "summary.json",
             {{"trials",
               {{{"seed", 1}, {"file", "trial_000.csv"}, {"fell", false}, {"completed", true}},
                {{"seed", 2}, {"file", "trial_001.csv"}, {"fell", true}, {"completed", false}}}}});
  nlohmann::json distances_json = nlohmann::json::array();
  for (double d : distances) distances_json.push_back(d);
  write_json(run / "summary.json", {{"course_cm", kCourseCm},
                                    {"seed", 1},
                                    {"quick", true},
                                    {"policies",
                                     {{{"name", "open-loop"},
                                       {"label", "zmp-open-loop"},
                                       {"engine", "zmp"},
                                       {"trained_on", nullptr},
                                       {"trials", distances.size()},
                                       {"distances_cm", distances_json},
                                       {"evaluation", "evaluations/zmp-open-loop"}}}}});
  return run;
}

std::set<std::string> image_sources(const std::string& html) {
  std::set<std::string> out;
  const std::regex img("<img src=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it) {
    out.insert((*it)[1]);
  }
  return out;
}

std::set<std::string> files_in(const fs::path& dir, const std::string& extension) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == extension) out.insert(e.path().filename().string());
  }
  return out;
}

std::string report_error_of(const fs::path& run, const fs::path& out) {
  try {
    write_run_report(run, out);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunReport, ThePageShowsEveryFigureTheFolderHoldsAndNoOther) {
  const fs::path run = make_run("run-report");
  const fs::path out = run.parent_path() / "report";
  const RunReport report = write_run_report(run, out);
  EXPECT_EQ(report.index_html, fs::absolute(out).lexically_normal() / "index.html");
  const std::string html = testing::read_file(out / "index.html");
  const std::set<std::string> pngs = files_in(out, ".png");
  EXPECT_EQ(image_sources(html), pngs);
  for (const char* expected :
       {"distance.png", "sensor_model.png", "joint_tracking.png", "accelerometer.png",
        "hip_roll_zmp-advised.png", "torso_path_zmp-open-loop.png"}) {
    EXPECT_TRUE(pngs.count(expected)) << expected;
  }
  for (const auto& png : pngs) {
    EXPECT_TRUE(fs::is_regular_file(out / fs::path(png).replace_extension(".csv"))) << png;
  }
  // What the run lacks is named, not linked.
  EXPECT_THAT(html, HasSubstr("no advice/advice.json"));
  EXPECT_THAT(html, HasSubstr("no demos/zmp/demonstrations.csv"));
  EXPECT_THAT(html, HasSubstr("Filmstrips: this report was drawn without the simulation"));
  EXPECT_TRUE(fs::is_regular_file(out / "summary.md"));
}

// The simulator's settings are on the page: the defaults for a run that records none, the run's
// own when it records them.
TEST(RunReport, ThePageNamesTheSimulatorsSettings) {
  const fs::path run = make_run("run-report-settings");
  const fs::path out = run.parent_path() / "report";
  write_run_report(run, out);
  EXPECT_THAT(testing::read_file(out / "index.html"),
              HasSubstr("physics step 1.0 ms, control cycle 20.0 ms, servo damping explicit, 10 "
                        "solver iterations"));
  nlohmann::json summary = nlohmann::json::parse(testing::read_file(run / "summary.json"));
  summary["physics_dt_s"] = 0.002;
  summary["servo_damping"] = "implicit";
  summary["solver_iterations"] = 5;
  write_json(run / "summary.json", summary);
  write_run_report(run, out);
  EXPECT_THAT(testing::read_file(out / "index.html"),
              HasSubstr("physics step 2.0 ms, control cycle 20.0 ms, servo damping implicit, 5 "
                        "solver iterations"));
}

TEST(RunReport, TheDistanceFigureCsvIsTheEvaluation) {
  const fs::path run = make_run("run-report-csv", {50.0, 120.0, 200.0, 80.0});
  const fs::path out = run.parent_path() / "report";
  write_run_report(run, out);
  const std::string csv = testing::read_file(out / "distance.csv");
  // label,policy,engine,trained_on,course_cm,trials,finished,whisker_low_cm,q1_cm,median_cm,...
  EXPECT_THAT(csv, HasSubstr("open-loop,open-loop,zmp,,200,4,1,50,72.5,100,140,200,\n"));
  const std::string md = testing::read_file(out / "summary.md");
  // Four trials are too few for a 95 % interval of the median: it is the whole range, and the
  // share finished has Wilson's interval.
  const Interval share = proportion_interval(1, 4);
  char finished[64];
  std::snprintf(finished, sizeof finished, "| 1/4 | %.0f to %.0f %% |", 100.0 * share.low,
                100.0 * share.high);
  EXPECT_THAT(md, HasSubstr("| zmp-open-loop (open-loop) | zmp | - | 4 | 100.0 | 50.0 to 200.0 | "
                            "72.5 | 140.0 | 50.0 | 200.0 " +
                            std::string(finished) + " AAMAS paper, 20 runs: max 327 cm |"));
}

TEST(RunReport, TheTorsoPathCsvIsTheTrialRecordings) {
  const fs::path run = make_run("run-report-paths");
  const fs::path out = run.parent_path() / "report";
  write_run_report(run, out);
  const CsvTable drawn = read_csv(out / "torso_path_zmp-open-loop.csv");
  ASSERT_EQ(drawn.rows.size(), 3u * 11u);
  const CsvTable trial1 =
      read_csv(run / "evaluations" / "zmp-open-loop" / "trials" / "trial_001.csv");
  for (std::size_t k = 0; k < 11; ++k) {
    const auto& row = drawn.rows[11 + k];
    EXPECT_EQ(row[drawn.column("trial")], 1.0);
    EXPECT_NEAR(row[drawn.column("x_cm")], 100.0 * (trial1.rows[k][2] - trial1.rows[0][2]), 1e-9);
    EXPECT_NEAR(row[drawn.column("y_cm")], 100.0 * (trial1.rows[k][3] - trial1.rows[0][3]), 1e-9);
  }
}

TEST(RunReport, AdviceRoundsAndDemonstrationsAreDrawnWhenTheRunHasThem) {
  const fs::path run = make_run("run-report-later");
  write_json(run / "advice" / "advice.json",
             {{"rounds",
               {{{"round", 0}, {"operator", nullptr}, {"median_cm", 80.0}, {"kept", true}},
                {{"round", 1},
                 {"operator", "ScaleSwing"},
                 {"value", 0.8},
                 {"median_cm", 120.0},
                 {"kept", true}}}}});
  fs::create_directories(run / "demos" / "zmp");
  std::ofstream(run / "demos" / "zmp" / "demonstrations.csv")
      << "t,acc_x_mps2,acc_y_mps2,left_x_mm,left_y_mm,right_x_mm,right_y_mm,session,run,time_s,"
         "time_to_fall_s\n"
      << "0,0.1,0.2,1,2,3,4,0,0,0.02,inf\n"
      << "12,0.3,-0.2,-1,-2,-3,-4,0,0,0.04,inf\n";
  const fs::path out = run.parent_path() / "report";
  write_run_report(run, out);
  const auto pngs = files_in(out, ".png");
  EXPECT_TRUE(pngs.count("advice_rounds.png"));
  EXPECT_TRUE(pngs.count("demonstrations.png"));
  EXPECT_EQ(image_sources(testing::read_file(out / "index.html")), pngs);
  // The CSV has the operator's name in it: a header and one line per round.
  const std::string rounds = testing::read_file(out / "advice_rounds.csv");
  EXPECT_EQ(std::count(rounds.begin(), rounds.end(), '\n'), 3) << rounds;
  EXPECT_NE(rounds.find("ScaleSwing"), std::string::npos) << rounds;
}

// Adds to the run a policy evaluated on `cycle` with the same seeds as the open-loop one.
void add_policy(const fs::path& run, const std::string& name, const std::string& label,
                const std::string& cycle, const std::vector<double>& distances,
                double course_cm = kCourseCm) {
  Evaluation e = evaluation(distances);
  e.policy = name;
  e.cycle = cycle;
  e.course_cm = course_cm;
  write_evaluation(run / "evaluations" / label, e, {{"label", label}});
  auto summary = nlohmann::json::parse(testing::read_file(run / "summary.json"));
  summary["policies"].push_back({{"name", name},
                                 {"label", label},
                                 {"engine", "zmp"},
                                 {"trained_on", nullptr},
                                 {"evaluation", "evaluations/" + label}});
  write_json(run / "summary.json", summary);
}

TEST(RunReport, EachPolicyIsComparedTrialByTrialWithThePlaybackItChanges) {
  const fs::path run = make_run("run-report-paired", {50.0, 120.0, 200.0});
  // On the open-loop cycle: seed 1001 further, 1002 within a step, 1003 shorter.
  add_policy(run, "hand-tuned", "zmp-hand-tuned", "cycles/zmp", {90.0, 122.0, 150.0});
  // On another cycle, with nothing of its own to compare against: no row.
  add_policy(run, "closed-loop", "zmp-closed-loop", "cycles/zmp-advised", {60.0, 60.0, 60.0});
  // On another course: named in the notes, not compared.
  add_policy(run, "sensor-joint", "zmp-sensor-joint", "cycles/zmp", {10.0, 10.0, 10.0}, 500.0);
  const fs::path out = run.parent_path() / "report";
  const RunReport report = write_run_report(run, out);
  const std::string md = testing::read_file(out / "summary.md");
  // The difference of the medians with its bootstrap interval over the three pairs.
  const std::vector<TrialResult> open_loop = evaluation({50.0, 120.0, 200.0}).trials;
  const std::vector<TrialResult> hand = evaluation({90.0, 122.0, 150.0}).trials;
  const BootstrapInterval b =
      bootstrap_median_difference(compare_paired(open_loop, hand, kDefaultTieCm, kCourseCm), 2000);
  char difference[96];
  std::snprintf(difference, sizeof difference, "| %+.1f (%+.1f to %+.1f) |", b.estimate_cm,
                b.low_cm, b.high_cm);
  EXPECT_THAT(md, HasSubstr("| zmp-hand-tuned | zmp-open-loop | 3 | 120.0 -> 122.0 | 1.02 " +
                            std::string(difference) + " 1 | 1 | 1 | 1.000 | 1 -> 0 | 1.000 |"));
  // Three pairs, all on one side, give a two-sided p of 2/8: the page says so.
  EXPECT_THAT(md, HasSubstr("With 3 pairs the sign test cannot reach p < 0.05"));
  EXPECT_THAT(md, ::testing::Not(HasSubstr("| zmp-closed-loop | zmp-open-loop")));
  EXPECT_THAT(md, ::testing::Not(HasSubstr("| zmp-sensor-joint | zmp-open-loop")));
  EXPECT_TRUE(std::any_of(report.notes.begin(), report.notes.end(), [](const std::string& n) {
    return n.find("zmp-sensor-joint against zmp-open-loop left out") != std::string::npos &&
           n.find("different courses") != std::string::npos;
  }));
}

TEST(RunReport, AMissingRunFolderIsAClearErrorAndWritesNothing) {
  const fs::path base = testing::temp_dir("run-report-missing");
  const fs::path out = base / "report";
  EXPECT_THAT(report_error_of(base / "no-such-run", out), HasSubstr("does not exist"));
  EXPECT_TRUE(fs::is_empty(base));
}

TEST(RunReport, AnEmptyEvaluationIsAClearErrorAndTheOldReportSurvives) {
  const fs::path run = make_run("run-report-empty");
  const fs::path out = run.parent_path() / "report";
  write_run_report(run, out);
  const std::string before = testing::read_file(out / "index.html");
  write_evaluation(run / "evaluations" / "zmp-open-loop", evaluation({}));
  auto summary = nlohmann::json::parse(testing::read_file(run / "summary.json"));
  summary["policies"][0].erase("distances_cm");
  write_json(run / "summary.json", summary);
  EXPECT_THAT(report_error_of(run, out), HasSubstr("the evaluation has no trials"));
  EXPECT_EQ(testing::read_file(out / "index.html"), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(run.parent_path()), fs::directory_iterator{}), 2)
      << "no temporary folder left beside the report";
}

TEST(RunReport, ANaNDistanceIsAClearErrorAndWritesNothing) {
  const fs::path run = make_run("run-report-nan");
  auto summary = nlohmann::json::parse(testing::read_file(run / "summary.json"));
  summary["policies"][0]["distances_cm"][1] = nullptr;  // how JSON writes NaN
  write_json(run / "summary.json", summary);
  const fs::path out = run.parent_path() / "report";
  EXPECT_THAT(report_error_of(run, out), HasSubstr("distance 1 is not a finite number"));
  EXPECT_FALSE(fs::exists(out));

  const fs::path run2 = make_run("run-report-nan-eval");
  auto e =
      nlohmann::json::parse(testing::read_file(run2 / "evaluations/zmp-open-loop/evaluation.json"));
  e["trials"][2]["distance_cm"] = nullptr;
  write_json(run2 / "evaluations/zmp-open-loop/evaluation.json", e);
  EXPECT_THAT(report_error_of(run2, run2.parent_path() / "report"),
              HasSubstr("trial 2: distance_cm"));
  EXPECT_FALSE(fs::exists(run2.parent_path() / "report"));
}

TEST(RunReport, TheCommandLineSaysWhatIsWrongInOneLine) {
  const fs::path base = testing::temp_dir("run-report-cli");
  const auto r = testing::run_gaitcoach("report --run '" + (base / "nope").string() + "' --out '" +
                                        (base / "report").string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, ::testing::StartsWith("error: run folder"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(base / "report"));
}

}  // namespace
}  // namespace gaitcoach
