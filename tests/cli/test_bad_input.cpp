// Bad input tried at scale (issue 20, item 5): every kind of file gaitcoach reads, mutated in
// the ways files go wrong (cut short, a byte flipped, a NaN, an infinity, a huge number, a column
// missing or one too many, empty, a directory in its place, a symlink loop, text that is not
// UTF-8), and the command that reads it run as a subprocess with a time limit. Every run must
// exit with status 2 and print one line naming the file, and leave no output folder behind:
// never a crash, a hang or a half-written result.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "controller/cycle/walk_cycle.hpp"
#include "controller/demonstration/demonstration_set.hpp"
#include "controller/policy/lwr_policy.hpp"
#include "controller/policy/sensor_joint_policy.hpp"
#include "controller/regress/regress_json.hpp"
#include "controller/regress/scenario.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/model.hpp"
#include "sim/uncertainty.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;

constexpr double kRunTimeoutS = 120.0;  // a hang is a failure, not a stuck test

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

// ---- the good inputs, written once per test into its folder -------------------------------

struct GoodFiles {
  fs::path root;
  fs::path cycle, demos, policy, uncertainty, scenario_yaml, scenario_json, baseline, urdf;
};

std::vector<Demonstration> demonstration_points(int T) {
  std::vector<Demonstration> points;
  for (int run = 0; run < 2; ++run) {
    for (int k = 0; k < 40; ++k) {
      Demonstration d;
      d.t = k % T;
      d.run = run;
      d.time_s = 0.02 * k;
      const double dev = run == 0 ? std::max(0.5, 4.0 - 0.25 * k) : 2.0 + 0.1 * k;
      d.sensors = {0.6 * dev, 0.8 * dev};
      d.correction = {1.0 + k, -2.0, 0.5, run == 0 ? 3.0 : -3.0};
      points.push_back(d);
    }
  }
  return points;
}

nlohmann::json scenario_cell_json(const fs::path& cycle) {
  // cycle last: a file cut anywhere in the cell loses it, and a cut cell is no valid one.
  return {
      {"name", "open-loop-short"}, {"trials", 1},           {"course_m", 0.05},       {"seed", 3},
      {"uncertainty", "none"},     {"policy", "open-loop"}, {"cycle", cycle.string()}};
}

GoodFiles write_good_files(const fs::path& root) {
  GoodFiles g;
  g.root = root;
  const int T = 50;
  CycleDirectory c;
  c.cycle = testing::stepping_cycle(T);
  c.sensors = testing::still_sensor_model(T);
  c.info = {{"engine", "stepping (test)"}};
  g.cycle = root / "cycle";
  save_cycle_directory(g.cycle, c);

  DemoDirectory demo;
  demo.cycle_dir = g.cycle;
  demo.info["smoothing_window"] =
      5;  // SensorSmoother::kDefaultWindow: the cycle needs no smoothed model
  demo.demonstrations.points = demonstration_points(T);
  mark_fall(demo.demonstrations, 0, 1, 0.8);
  g.demos = root / "demos";
  save_demo_directory(g.demos, demo);

  g.policy = root / "policy";
  std::vector<SensorJointExample> joints;
  for (const auto& d : demo.demonstrations.points) {
    joints.push_back({d.t, d.sensors[0], d.sensors[1], 0.001 * d.correction.left_x_mm,
                      -0.001 * d.correction.left_y_mm});
  }
  std::stringstream sensor_joint;
  sensor_joint << to_json(fit_sensor_joint_model(joints)).dump(1) << "\n";
  save_policy_directory(g.policy, LwrPolicy(T, demo.demonstrations.points),
                        {{"smoothing_window", 5}, {"median_correction_speed_mm_per_s", 20.0}},
                        {{"sensor_joint.json", sensor_joint.str()}});

  fs::create_directories(root / "files");
  g.uncertainty = root / "files" / "uncertainty.json";
  spit(g.uncertainty, sim::uncertainty_json(sim::UncertaintyConfig::defaults()));

  g.scenario_yaml = root / "files" / "nightly.yaml";
  {
    const nlohmann::json cell = scenario_cell_json(g.cycle);
    std::string yaml = "description: one short cell\ncells:\n";
    bool first = true;
    for (const char* key :
         {"name", "trials", "course_m", "seed", "uncertainty", "policy", "cycle"}) {
      yaml += std::string(first ? "  - " : "    ") + key + ": " +
              (cell[key].is_string() ? cell[key].get<std::string>() : cell[key].dump()) + "\n";
      first = false;
    }
    spit(g.scenario_yaml, yaml);
  }
  g.scenario_json = root / "files" / "nightly.json";
  spit(g.scenario_json,
       nlohmann::ordered_json{{"cells", {scenario_cell_json(g.cycle)}}}.dump(1) + "\n");

  g.baseline = root / "files" / "regress.json";
  {
    Evaluation e;
    e.policy = "open-loop";
    e.engine = "stepping";
    e.cycle = g.cycle.string();
    e.course_cm = 5.0;
    e.seed = 3;
    e.uncertainty = "none";
    TrialResult t;
    t.seed = 3;
    t.distance_cm = 2.5;
    t.fell = true;
    t.time_s = 1.5;
    t.fall_direction = FallDirection::kForward;
    t.control_cycles = 75;
    e.trials = {t};
    nlohmann::ordered_json doc = {{"format", "gaitcoach-regress"},
                                  {"version", 1},
                                  {"run_time", "2026-12-20T00:00:00Z"},
                                  {"cells",
                                   {{{"name", "open-loop-short"},
                                     {"config_hash", "0"},
                                     {"evaluation", evaluation_to_json(e)}}}}};
    spit(g.baseline, doc.dump(1) + "\n");
  }

  g.urdf = root / "files" / "nao.urdf";
  spit(g.urdf, builtin_nao_urdf());
  return g;
}

// ---- the mutations ---------------------------------------------------------------------

enum class Format { kCsv, kJson, kYaml, kXml };

// Where in a file its numbers are mutated: a CSV cell (row of data, column), or the number after
// an anchor in the text.
struct NumberAt {
  int row = 3;
  std::string column;
  std::string anchor;
};

struct InputFile {
  std::string label;  // test output: "cycle/walk_cycle.csv"
  fs::path file;      // the file mutated, in a copy of the good set
  Format format;
  NumberAt number;       // the number NaN, infinity, huge and a flipped byte go into
  std::string required;  // a column (CSV), key (JSON, YAML) or element (XML) it cannot do without
  std::string text;      // a piece of text that non-UTF-8 bytes replace
  std::string command;   // the gaitcoach command that reads it; OUT and DB are filled in
};

struct Mutation {
  std::string name;
  // Changes the file; false when it does not apply to this kind of file.
  std::function<bool(const InputFile&)> apply;
};

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  return cells;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

// The span of the number a NumberAt names.
std::pair<std::size_t, std::size_t> number_span(const InputFile& f, const std::string& text) {
  if (f.format == Format::kCsv) {
    const auto lines = testing::lines(text);
    const auto header = split_cells(lines.at(0));
    const auto col = static_cast<std::size_t>(
        std::find(header.begin(), header.end(), f.number.column) - header.begin());
    EXPECT_LT(col, header.size()) << f.label << ": no column " << f.number.column;
    std::size_t at = 0;
    for (int r = 0; r <= f.number.row; ++r) at = text.find('\n', at) + 1;
    for (std::size_t c = 0; c < col; ++c) at = text.find(',', at) + 1;
    std::size_t end = at;
    while (end < text.size() && text[end] != ',' && text[end] != '\n') ++end;
    return {at, end};
  }
  std::size_t at = text.find(f.number.anchor);
  EXPECT_NE(at, std::string::npos) << f.label << ": no " << f.number.anchor;
  at += f.number.anchor.size();
  while (at < text.size() && std::string_view(" \t:=\"'").find(text[at]) != std::string::npos) ++at;
  std::size_t end = at;
  while (end < text.size() &&
         std::string_view("+-.0123456789eE").find(text[end]) != std::string_view::npos)
    ++end;
  EXPECT_GT(end, at) << f.label << ": no number after " << f.number.anchor;
  return {at, end};
}

bool replace_number(const InputFile& f, const std::string& csv, const std::string& json,
                    const std::string& yaml, const std::string& xml) {
  std::string text = slurp(f.file);
  const auto [at, end] = number_span(f, text);
  const std::string& with = f.format == Format::kCsv    ? csv
                            : f.format == Format::kJson ? json
                            : f.format == Format::kYaml ? yaml
                                                        : xml;
  text.replace(at, end - at, with);
  spit(f.file, text);
  return true;
}

bool drop_required(const InputFile& f) {
  if (f.required.empty()) return false;  // a file with nothing required (uncertainty.json)
  std::string text = slurp(f.file);
  switch (f.format) {
    case Format::kCsv: {
      auto lines = testing::lines(text);
      const auto header = split_cells(lines.at(0));
      const auto col = static_cast<std::size_t>(
          std::find(header.begin(), header.end(), f.required) - header.begin());
      EXPECT_LT(col, header.size()) << f.label;
      for (auto& line : lines) {
        auto cells = split_cells(line);
        if (col < cells.size()) cells.erase(cells.begin() + static_cast<std::ptrdiff_t>(col));
        line = join(cells, ",");
      }
      text = join(lines, "\n") + "\n";
      break;
    }
    case Format::kJson: {
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
      EXPECT_TRUE(j.contains(f.required)) << f.label;
      j.erase(f.required);
      text = j.dump(1) + "\n";
      break;
    }
    case Format::kYaml: {
      auto lines = testing::lines(text);
      std::erase_if(lines, [&](const std::string& l) {
        return l.find(" " + f.required + ":") != std::string::npos ||
               l.rfind(f.required + ":", 0) == 0;
      });
      text = join(lines, "\n") + "\n";
      break;
    }
    case Format::kXml: {
      // The first element of that name, whole: <limit .../> or <inertial>...</inertial>.
      const std::size_t at = text.find("<" + f.required);
      EXPECT_NE(at, std::string::npos) << f.label;
      std::size_t end = text.find("/>", at);
      const std::size_t close = text.find("</" + f.required + ">", at);
      const std::size_t open_end = text.find('>', at);
      if (text[open_end - 1] != '/') end = close + f.required.size() + 1;
      text.erase(at, end + 2 - at);
      break;
    }
  }
  spit(f.file, text);
  return true;
}

bool add_column(const InputFile& f) {
  if (f.format != Format::kCsv) return false;
  auto lines = testing::lines(slurp(f.file));
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i] += i == 0 ? ",extra_column" : ",1";
  spit(f.file, join(lines, "\n") + "\n");
  return true;
}

std::vector<Mutation> mutations() {
  return {
      {"truncated",
       [](const InputFile& f) {
         const std::string text = slurp(f.file);
         spit(f.file, text.substr(0, text.size() / 2));
         return true;
       }},
      {"byte flipped",
       [](const InputFile& f) {
         std::string text = slurp(f.file);
         const auto [at, end] = number_span(f, text);
         std::size_t digit = at;
         while (digit < end && !std::isdigit(static_cast<unsigned char>(text[digit]))) ++digit;
         text[digit] = static_cast<char>(text[digit] ^ 0x80);
         spit(f.file, text);
         return true;
       }},
      {"NaN", [](const InputFile& f) { return replace_number(f, "nan", "NaN", ".nan", "nan"); }},
      {"infinity",
       [](const InputFile& f) { return replace_number(f, "inf", "1e999", ".inf", "inf"); }},
      {"huge number",
       [](const InputFile& f) { return replace_number(f, "1e300", "1e300", "1e300", "1e300"); }},
      {"missing column", drop_required},
      {"extra column", add_column},
      {"empty file",
       [](const InputFile& f) {
         spit(f.file, "");
         return true;
       }},
      {"directory in its place",
       [](const InputFile& f) {
         fs::remove(f.file);
         fs::create_directory(f.file);
         return true;
       }},
      {"symlink loop",
       [](const InputFile& f) {
         fs::remove(f.file);
         fs::create_symlink(f.file.filename(), f.file);
         return true;
       }},
      {"not UTF-8",
       [](const InputFile& f) {
         std::string text = slurp(f.file);
         const std::size_t at = text.find(f.text);
         EXPECT_NE(at, std::string::npos) << f.label << ": no " << f.text;
         // Latin-1 bytes where UTF-8 is expected: an e acute and a y diaeresis.
         text.replace(at, f.text.size(), f.text.substr(0, 2) + "\xe9\xff" + f.text.substr(2));
         spit(f.file, text);
         return true;
       }},
  };
}

// ---- running them ----------------------------------------------------------------------

struct Tally {
  int tried = 0;
  int passed = 0;
};

void copy_tree(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

// The good set in `work`, with the file's path there.
InputFile in_copy(const InputFile& f, const GoodFiles& good, const fs::path& work) {
  copy_tree(good.root / "good", work);
  InputFile g = f;
  g.file = work / fs::relative(f.file, good.root / "good");
  return g;
}

std::string fill(std::string command, const fs::path& work, const GoodFiles& good,
                 const fs::path& out) {
  auto put = [&command](const std::string& key, const std::string& value) {
    for (std::size_t at; (at = command.find(key)) != std::string::npos;)
      command.replace(at, key.size(), value);
  };
  put("{OUT}", quoted(out));
  put("{DB}", quoted(work / "history.db"));
  put("{CYCLE}", quoted(work / fs::relative(good.cycle, good.root / "good")));
  put("{DEMOS}", quoted(work / fs::relative(good.demos, good.root / "good")));
  put("{POLICY}", quoted(work / fs::relative(good.policy, good.root / "good")));
  put("{UNCERTAINTY}", quoted(work / fs::relative(good.uncertainty, good.root / "good")));
  put("{SCENARIO_YAML}", quoted(work / fs::relative(good.scenario_yaml, good.root / "good")));
  put("{SCENARIO_JSON}", quoted(work / fs::relative(good.scenario_json, good.root / "good")));
  put("{BASELINE}", quoted(work / fs::relative(good.baseline, good.root / "good")));
  put("{URDF}", quoted(work / fs::relative(good.urdf, good.root / "good")));
  return command;
}

// A short evaluation: one trial, 5 cm, at most 1 simulated second.
const char* kEvaluate =
    "evaluate --cycle {CYCLE} --trials 1 --course 0.05 --max-seconds 1 --threads 1 --db {DB} "
    "--out {OUT}";

void try_file(const InputFile& file, const GoodFiles& good, Tally& tally) {
  const fs::path work = good.root / "work";
  // The unchanged files: the command runs and exits 0, so each failure below is the mutation's.
  // regress has no limit on a trial's simulated time, which the instrumented build takes long to
  // walk: its files are checked by the readers it calls instead.
  if (file.command.rfind("regress", 0) == 0) {
    const InputFile f = in_copy(file, good, work);
    EXPECT_NO_THROW(load_scenario(work / fs::relative(good.scenario_yaml, good.root / "good")));
    EXPECT_NO_THROW(load_scenario(work / fs::relative(good.scenario_json, good.root / "good")));
    EXPECT_NO_THROW(read_regress_json(work / fs::relative(good.baseline, good.root / "good")));
  } else {
    const InputFile f = in_copy(file, good, work);
    const fs::path out = good.root / "out";
    fs::remove_all(out);
    const auto r = testing::run_gaitcoach(fill(f.command, work, good, out), kRunTimeoutS);
    ASSERT_EQ(r.status, 0) << file.label << " unchanged: " << r.out << r.err;
  }
  for (const Mutation& m : mutations()) {
    const InputFile f = in_copy(file, good, work);
    if (!m.apply(f)) continue;
    ++tally.tried;
    const fs::path out = good.root / "out";
    fs::remove_all(out);
    const auto r = testing::run_gaitcoach(fill(f.command, work, good, out), kRunTimeoutS);
    std::string line = r.err;
    while (!line.empty() && line.back() == '\n') line.pop_back();
    const std::string where = file.label + ", " + m.name + ": ";
    bool ok = true;
    if (r.status != 2) {
      ADD_FAILURE() << where << "exit status " << r.status << " (124: timed out), expected 2\n"
                    << r.out << r.err;
      ok = false;
    } else if (line.empty() || line.find('\n') != std::string::npos ||
               line.rfind("error: ", 0) != 0) {
      ADD_FAILURE() << where << "expected one line 'error: ...' on stderr, got:\n" << r.err;
      ok = false;
    } else if (line.find(f.file.filename().string()) == std::string::npos) {
      ADD_FAILURE() << where << "the error does not name " << f.file.filename() << ":\n" << line;
      ok = false;
    }
    if (fs::exists(out)) {
      ADD_FAILURE() << where << "left an output folder " << out;
      ok = false;
    }
    if (ok) ++tally.passed;
  }
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    good_ = write_good_files(root_ / "good");
    good_.root = root_;
  }
  void TearDown() override {
    std::printf("bad input, %s: %d cases tried, %d passed\n",
                ::testing::UnitTest::GetInstance()->current_test_info()->name(), tally_.tried,
                tally_.passed);
    EXPECT_EQ(tally_.passed, tally_.tried);
  }
  void run(const std::vector<InputFile>& files) {
    for (const InputFile& f : files) try_file(f, good_, tally_);
  }
  fs::path root_;
  GoodFiles good_;
  Tally tally_;
};

TEST(BadArguments, AStrayWordIsRefusedByACommandThatTakesOnlyFlags) {
  // A shell glob that matched two folders once passed one of them on unread.
  const auto base = testing::temp_dir("bad-arguments");
  const auto r =
      testing::run_gaitcoach("evaluate --cycle '" + (base / "a").string() + "' '" +
                             (base / "b").string() + "' --out '" + (base / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("gaitcoach evaluate: unexpected argument '" +
                                          (base / "b").string() + "'"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(base / "out"));
}

TEST_F(BadInput, CycleDirectory) {
  run({{"cycle/walk_cycle.csv", good_.cycle / "walk_cycle.csv", Format::kCsv,
        NumberAt{3, "LKneePitch_rad", ""}, "LKneePitch_rad", "LKneePitch_rad", kEvaluate},
       {"cycle/sensor_model.csv", good_.cycle / "sensor_model.csv", Format::kCsv,
        NumberAt{3, "mean_acc_x_mps2", ""}, "sigma_acc_x_mps2", "mean_acc_x_mps2", kEvaluate},
       {"cycle/cycle.json", good_.cycle / "cycle.json", Format::kJson,
        NumberAt{0, "", "\"timestep_s\""}, "T", "timestep_s", kEvaluate}});
}

TEST_F(BadInput, DemonstrationDirectory) {
  const char* train = "train --demos {DEMOS} --out {OUT}";
  run({{"demos/demonstrations.csv", good_.demos / "demonstrations.csv", Format::kCsv,
        NumberAt{3, "left_x_mm", ""}, "acc_x_mps2", "left_x_mm", train},
       {"demos/demo.json", good_.demos / "demo.json", Format::kJson,
        NumberAt{0, "", "\"smoothing_window\""}, "cycle_dir", "cycle_dir", train}});
}

TEST_F(BadInput, PolicyDirectory) {
  const std::string closed = std::string(kEvaluate) + " --policy closed-loop --policy-dir {POLICY}";
  const std::string joint = std::string(kEvaluate) + " --policy sensor-joint --policy-dir {POLICY}";
  run({{"policy/policy.json", good_.policy / "policy.json", Format::kJson,
        NumberAt{0, "", "\"smoothing_window\""}, "T", "policy", closed},
       {"policy/demonstrations.csv", good_.policy / "demonstrations.csv", Format::kCsv,
        NumberAt{3, "acc_y_mps2", ""}, "right_y_mm", "right_y_mm", closed},
       {"policy/sensor_joint.json", good_.policy / "sensor_joint.json", Format::kJson,
        NumberAt{0, "", "\"mean_rad\""}, "couplings", "couplings", joint}});
}

TEST_F(BadInput, UncertaintyFile) {
  run({{"uncertainty.json", good_.uncertainty, Format::kJson, NumberAt{0, "", "\"backlash_rad\""},
        "", "backlash_rad", std::string(kEvaluate) + " --uncertainty {UNCERTAINTY}"}});
}

TEST_F(BadInput, ScenarioFile) {
  const char* regress = "regress --scenarios {SCENARIO} --db {DB} --out {OUT} --threads 1";
  auto with = [&](const char* which) {
    std::string c = regress;
    c.replace(c.find("{SCENARIO}"), 10, which);
    return c;
  };
  run({{"nightly.yaml", good_.scenario_yaml, Format::kYaml, NumberAt{0, "", "course_m"}, "cycle",
        "open-loop", with("{SCENARIO_YAML}")},
       {"nightly.json", good_.scenario_json, Format::kJson, NumberAt{0, "", "\"course_m\""},
        "cells", "open-loop", with("{SCENARIO_JSON}")}});
}

TEST_F(BadInput, BaselineFile) {
  run({{"regress.json", good_.baseline, Format::kJson, NumberAt{0, "", "\"distance_cm\""}, "cells",
        "open-loop-short",
        "regress --scenarios {SCENARIO_YAML} --baseline {BASELINE} --db {DB} --out {OUT} "
        "--threads 1"}});
}

TEST_F(BadInput, UrdfFile) {
  run({{"nao.urdf", good_.urdf, Format::kXml, NumberAt{0, "", "<mass value="}, "limit",
        "LKneePitch", std::string(kEvaluate) + " --urdf {URDF}"}});
}

}  // namespace
}  // namespace gaitcoach
