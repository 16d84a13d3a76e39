// `evaluate --perturb JOINT:DELTA_RAD@TIME_S`: one joint command changed once, in the trial loop
// of the evaluation, and nothing else changed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "controller/evaluation/evaluation.hpp"
#include "controller/evaluation/joint_perturbation.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/playback/playback.hpp"
#include "robot/error.hpp"
#include "robot/io/csv_table.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

using testing::kCycle_s;

struct Written {
  double time_s;
  JointCommand command;
};

// Walks forward at 0.1 m/s whatever it is told, and keeps every command written to it.
class RecordingRobot : public ObservedRobot {
 public:
  explicit RecordingRobot(std::vector<Written>* log) : log_(log) {}
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = time_s_ = static_cast<double>(reads_++) * kCycle_s;
    return f;
  }
  void write(const JointCommand& c) override { log_->push_back({time_s_, c}); }
  double cycle_s() const override { return kCycle_s; }
  Observation observe() const override {
    Observation o;
    o.time_s = time_s_;
    o.torso_position_m = {0.1 * time_s_, 0.0, 0.3};
    return o;
  }

 private:
  std::vector<Written>* log_;
  double time_s_ = 0.0;
  long reads_ = 0;
};

struct Trial {
  EvaluatedTrial trial;
  std::vector<Written> written;
};

Trial run_trial(const std::optional<JointPerturbation>& perturbation) {
  const OpenLoopPolicy policy(testing::tiny_cycle(kCycle_s));
  EvaluationSpec spec;
  spec.course_m = 0.3;  // 3 s at 0.1 m/s
  spec.record = TrialRecording::kFull;
  spec.perturbation = perturbation;
  Trial t;
  RecordingRobot robot(&t.written);
  auto controller = policy.start(kCycle_s);
  t.trial = run_evaluation_trial(*controller, robot, spec, 1);
  return t;
}

TEST(Perturbation, ZeroRadiansGivesTheUnperturbedTrial) {
  const Trial plain = run_trial(std::nullopt);
  const Trial zero = run_trial(JointPerturbation{LHipPitch, 0.0, 1.0});
  ASSERT_EQ(zero.written.size(), plain.written.size());
  for (std::size_t i = 0; i < plain.written.size(); ++i) {
    EXPECT_EQ(zero.written[i].command.position_rad, plain.written[i].command.position_rad) << i;
    EXPECT_EQ(zero.written[i].command.stiffness, plain.written[i].command.stiffness) << i;
  }
  EXPECT_EQ(zero.trial.result.distance_cm, plain.trial.result.distance_cm);
  EXPECT_EQ(zero.trial.result.control_cycles, plain.trial.result.control_cycles);
  EXPECT_FALSE(plain.trial.perturbed_at_s);
  ASSERT_TRUE(zero.trial.perturbed_at_s);  // applied, of zero size
  EXPECT_DOUBLE_EQ(*zero.trial.perturbed_at_s, 1.0);
}

TEST(Perturbation, AddsTheDeltaToOneJointInExactlyOneCycleAtTheTime) {
  const Trial plain = run_trial(std::nullopt);
  const Trial kicked = run_trial(JointPerturbation{LHipPitch, 0.05, 1.0});
  ASSERT_EQ(kicked.written.size(), plain.written.size());
  int changed_cycles = 0;
  for (std::size_t i = 0; i < plain.written.size(); ++i) {
    const auto& a = plain.written[i].command.position_rad;
    const auto& b = kicked.written[i].command.position_rad;
    if (a == b) continue;
    ++changed_cycles;
    // The first cycle at or after 1 s: 50 cycles of 20 ms after the first read at 0 s.
    EXPECT_NEAR(plain.written[i].time_s, 1.0, 1e-9);
    EXPECT_EQ(i, 50u);
    for (int j = 0; j < kJointCount; ++j) {
      if (j == LHipPitch) {
        EXPECT_NEAR(b[j] - a[j], 0.05, 1e-12);
      } else {
        EXPECT_EQ(b[j], a[j]) << joint_name(static_cast<Joint>(j));
      }
    }
  }
  EXPECT_EQ(changed_cycles, 1);
  ASSERT_TRUE(kicked.trial.perturbed_at_s);
  EXPECT_NEAR(*kicked.trial.perturbed_at_s, 1.0, 1e-9);
  // The recording shows the command as written, perturbed.
  ASSERT_GT(kicked.trial.record.size(), 50u);
  ASSERT_TRUE(kicked.trial.record[50].command && plain.trial.record[50].command);
  EXPECT_NEAR(kicked.trial.record[50].command->position_rad[LHipPitch] -
                  plain.trial.record[50].command->position_rad[LHipPitch],
              0.05, 1e-12);
}

TEST(Perturbation, NeverAppliedWhenTheTrialEndsBeforeItsTime) {
  const Trial late = run_trial(JointPerturbation{LHipPitch, 0.05, 100.0});
  EXPECT_FALSE(late.trial.perturbed_at_s);
  EXPECT_EQ(late.written.size(), run_trial(std::nullopt).written.size());
}

TEST(Perturbation, ParsesJointDeltaAndTime) {
  const JointPerturbation p = parse_joint_perturbation("LHipPitch:1e-9@1.0");
  EXPECT_EQ(p.joint, LHipPitch);
  EXPECT_EQ(p.delta_rad, 1e-9);
  EXPECT_EQ(p.time_s, 1.0);
  const JointPerturbation n = parse_joint_perturbation("RAnkleRoll:-0.05@0");
  EXPECT_EQ(n.joint, RAnkleRoll);
  EXPECT_EQ(n.delta_rad, -0.05);
  EXPECT_EQ(n.time_s, 0.0);
  for (const char* bad : {"", "LHipPitch", "LHipPitch:0.05", "LHipPitch@1", ":0.05@1", "Hip:0.05@1",
                          "LHipPitch:@1", "LHipPitch:x@1", "LHipPitch:nan@1", "LHipPitch:0.05@",
                          "LHipPitch:0.05@-1", "LHipPitch:0.05@inf", "RHipYawPitch:0.05@1"}) {
    try {
      parse_joint_perturbation(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), StartsWith("--perturb: ")) << bad;
      EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("\n"))) << bad;
    }
  }
}

// On the simulated Nao, through the command line: the command is perturbed in one recorded
// cycle, the robot's joints move differently afterwards, and 0 rad changes nothing.
class CliPerturb : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::temp_dir("cli-perturb"));
    CycleDirectory c;
    c.cycle = testing::stepping_cycle();
    c.sensors = testing::still_sensor_model(c.cycle.T());
    c.info = {{"engine", "stepping (test)"}};
    save_cycle_directory(*dir_ / "cycle", c);
  }
  static void TearDownTestSuite() { delete dir_; }

  static testing::RunResult evaluate(const std::string& name, const std::string& extra) {
    return testing::run_gaitcoach("evaluate --cycle '" + (*dir_ / "cycle").string() +
                                  "' --trials 1 --course 0.5 --max-seconds 2 --record full "
                                  "--threads 1 --db '" +
                                  (*dir_ / "gaitcoach.db").string() + "' --out '" +
                                  (*dir_ / name).string() + "' " + extra);
  }
  static CsvTable trial(const std::string& name) {
    // The open loop's correction columns are NaN: it does not correct.
    return read_csv(*dir_ / name / "trials" / "trial_000.csv", true);
  }
  static std::size_t column(const CsvTable& t, const std::string& name) {
    const auto at = std::find(t.columns.begin(), t.columns.end(), name);
    EXPECT_NE(at, t.columns.end()) << name;
    return static_cast<std::size_t>(at - t.columns.begin());
  }
  static fs::path* dir_;
};
fs::path* CliPerturb::dir_ = nullptr;

TEST_F(CliPerturb, ChangesOneCommandOnceAndTheRobotAfterIt) {
  const auto plain = evaluate("plain", "");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto kicked = evaluate("kicked", "--perturb LHipPitch:0.05@1.0");
  ASSERT_EQ(kicked.status, 0) << kicked.err;
  EXPECT_THAT(kicked.out, HasSubstr("perturbed LHipPitch by 0.05 rad at 1 s in 1 of 1 trials"));
  const CsvTable a = trial("plain"), b = trial("kicked");
  ASSERT_EQ(a.columns, b.columns);
  const std::size_t time = column(a, "time_s"), cmd = column(a, command_column(LHipPitch)),
                    pos = column(a, position_column(LHipPitch));
  std::vector<std::size_t> changed;
  std::size_t first_position_change = a.rows.size();
  for (std::size_t i = 0; i < std::min(a.rows.size(), b.rows.size()); ++i) {
    if (a.rows[i][cmd] != b.rows[i][cmd]) changed.push_back(i);
    if (a.rows[i][pos] != b.rows[i][pos] && first_position_change == a.rows.size()) {
      first_position_change = i;
    }
  }
  ASSERT_EQ(changed.size(), 1u);
  const std::size_t k = changed.front();
  EXPECT_GE(a.rows[k][time], 1.0);
  EXPECT_LT(a.rows[k - 1][time], 1.0);
  EXPECT_NEAR(b.rows[k][cmd] - a.rows[k][cmd], 0.05, 1e-9);
  // Before the perturbation the two trials are the same world; after it the hip moved otherwise.
  EXPECT_GT(first_position_change, k);
  EXPECT_LT(first_position_change, a.rows.size());

  const auto j = nlohmann::json::parse(testing::read_file(*dir_ / "kicked" / "evaluation.json"));
  EXPECT_EQ(j["perturbation"]["joint"], "LHipPitch");
  EXPECT_EQ(j["perturbation"]["delta_rad"], 0.05);
  EXPECT_EQ(j["perturbation"]["time_s"], 1.0);
  EXPECT_EQ(j["perturbation"]["applied_trials"], 1);
  const auto p = nlohmann::json::parse(testing::read_file(*dir_ / "plain" / "evaluation.json"));
  EXPECT_FALSE(p.contains("perturbation"));
}

TEST_F(CliPerturb, ZeroRadiansRecordsTheSameTrial) {
  const auto plain = evaluate("plain0", "");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto zero = evaluate("zero", "--perturb LHipPitch:0@1.0");
  ASSERT_EQ(zero.status, 0) << zero.err;
  EXPECT_EQ(testing::read_file(*dir_ / "zero" / "trials" / "trial_000.csv"),
            testing::read_file(*dir_ / "plain0" / "trials" / "trial_000.csv"));
  EXPECT_EQ(testing::read_file(*dir_ / "zero" / "trials.csv"),
            testing::read_file(*dir_ / "plain0" / "trials.csv"));
}

TEST_F(CliPerturb, BadValueIsOneLineExitTwoAndNothingWritten) {
  for (const std::string bad : {"Knee:0.05@1", "LHipPitch:abc@1", "LHipPitch:0.05", "LHipPitch"}) {
    const auto r = evaluate("bad", "--perturb '" + bad + "'");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("error: --perturb: ")) << bad;
    EXPECT_THAT(r.err, HasSubstr(bad));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(*dir_ / "bad")) << bad;
  }
}

}  // namespace
}  // namespace gaitcoach
