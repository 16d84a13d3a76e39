#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "controller/capture/capture.hpp"
#include "controller/evaluation/evaluation.hpp"
#include "controller/loop/trial_record.hpp"
#include "controller/playback/playback.hpp"
#include "reports/evaluation_io.hpp"
#include "robot/error.hpp"
#include "sim/sim_robot.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// A synthetic recording: the 12 Joints move on sines of a known period, the sensors are a known
// mean plus seeded noise of a known spread.
RecordedTrial synthetic_trial(double period_rows, int rows, bool with_phase, std::uint64_t seed,
                              double noise_sigma) {
  RecordedTrial trial;
  trial.name = "synthetic-" + std::to_string(seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  for (int i = 0; i < rows; ++i) {
    TrialRecord r;
    const double phase = std::fmod(i / period_rows, 1.0);
    r.cycle = i;
    r.time_s = 0.02 * i;
    if (with_phase) r.phase = phase;
    r.command.emplace();
    int k = 0;
    for (Joint j : paper_joints()) {
      r.command->position_rad[j] = 0.1 * (k + 1) * std::sin(kTwoPi * phase + 0.3 * k);
      ++k;
    }
    r.command->position_rad[LShoulderPitch] = 1.4 + 0.05 * std::sin(kTwoPi * phase);
    r.sensors[kAccX] = 0.5 * std::sin(kTwoPi * phase) + noise(rng);
    r.sensors[kAccZ] = 9.81 + noise(rng);
    r.seen.emplace();
    trial.records.push_back(std::move(r));
  }
  return trial;
}

TEST(Capture, RecoversPeriodAndMeanByPhase) {
  std::vector<RecordedTrial> trials{synthetic_trial(50, 1000, true, 1, 0.0),
                                    synthetic_trial(50, 800, true, 2, 0.0)};
  const CaptureResult r = capture_cycle(trials, {});
  EXPECT_EQ(r.method, "phase");
  EXPECT_EQ(r.cycle.cycle.T(), 50);
  EXPECT_NEAR(r.period_s, 1.0, 1e-9);
  // Every cycle equals the generating sines, so the mean does too.
  for (int t = 0; t < 50; ++t) {
    const double expected = 0.1 * std::sin(kTwoPi * t / 50.0);
    EXPECT_NEAR(r.cycle.cycle.at(t)[LShoulderRoll], expected, 1e-9) << t;
    // A joint outside the 12 holds its mean.
    EXPECT_NEAR(r.cycle.cycle.at(t)[LShoulderPitch], 1.4, 1e-3);
  }
}

TEST(Capture, LeavesOutTheCycleInWhichTheWalkWasAskedToStop) {
  // 20 cycles of 50 rows; the last complete one (rows 900-949, the tail after it is no whole
  // cycle) is the stop: the hip roll is 0.2 rad off there, at the usual length.
  RecordedTrial trial = synthetic_trial(50, 1000, true, 1, 0.0);
  for (int i = 900; i < 950; ++i) trial.records[i].command->position_rad[LHipRoll] += 0.2;
  const CaptureResult r = capture_cycle({trial}, {});
  CaptureOptions keep_last;
  keep_last.skip_last_cycles = 0;
  const CaptureResult all = capture_cycle({trial}, keep_last);
  EXPECT_EQ(all.cycles_averaged, r.cycles_averaged + 1);
  for (int t = 0; t < 50; ++t) {
    const double expected = 0.3 * std::sin(kTwoPi * t / 50.0 + 0.6);  // k = 2 of the 12
    EXPECT_NEAR(r.cycle.cycle.at(t)[LHipRoll], expected, 1e-9) << t;
    EXPECT_NEAR(all.cycle.cycle.at(t)[LHipRoll], expected + 0.2 / all.cycles_averaged, 1e-9) << t;
  }
  EXPECT_EQ(r.cycle.info["skip_last_cycles"], 1);
}

TEST(Capture, RecoversPeriodByPeriodicityWithoutPhase) {
  std::vector<RecordedTrial> trials{synthetic_trial(37.5, 900, false, 3, 0.0)};
  const CaptureResult r = capture_cycle(trials, {});
  EXPECT_EQ(r.method, "periodicity");
  EXPECT_NEAR(r.period_s, 0.02 * 37.5, 0.02 * 0.5);
  EXPECT_GE(r.cycle.cycle.T(), 37);
  EXPECT_LE(r.cycle.cycle.T(), 38);
  // The captured cycle starts somewhere in the gait; its shape must still be the sine's: the
  // hip roll (amplitude 0.3) spans 0.6.
  double lo = 1e9, hi = -1e9;
  for (int t = 0; t < r.cycle.cycle.T(); ++t) {
    lo = std::min(lo, r.cycle.cycle.at(t)[LHipRoll]);
    hi = std::max(hi, r.cycle.cycle.at(t)[LHipRoll]);
  }
  EXPECT_NEAR(hi - lo, 0.6, 0.02);
}

TEST(Capture, SensorModelGivesKnownMeanAndSigma) {
  std::vector<RecordedTrial> trials;
  for (std::uint64_t s = 1; s <= 6; ++s) trials.push_back(synthetic_trial(50, 2000, true, s, 0.2));
  const CaptureResult r = capture_cycle(trials, {});
  ASSERT_EQ(r.cycle.sensors.T(), 50);
  EXPECT_GT(r.cycles_averaged, 200);
  double sigma_sum = 0.0;
  for (int t = 0; t < 50; ++t) {
    const auto& mean = r.cycle.sensors.mean[static_cast<std::size_t>(t)];
    EXPECT_NEAR(mean[kAccX], 0.5 * std::sin(kTwoPi * t / 50.0), 0.06) << t;
    EXPECT_NEAR(mean[kAccZ], 9.81, 0.06);
    sigma_sum += r.cycle.sensors.sigma[static_cast<std::size_t>(t)][kAccZ];
  }
  // Resampling at a fraction of a row averages two noisy samples; σ lies between 0.2/√2 and 0.2.
  EXPECT_GT(sigma_sum / 50, 0.13);
  EXPECT_LT(sigma_sum / 50, 0.21);
}

TEST(Capture, ModelsTheRunningMeanWhenAsked) {
  std::vector<RecordedTrial> trials;
  for (std::uint64_t s = 1; s <= 6; ++s) trials.push_back(synthetic_trial(50, 2000, true, s, 0.2));
  const CaptureResult plain = capture_cycle(trials, {});
  EXPECT_FALSE(plain.cycle.smoothed);
  CaptureOptions over_a_cycle;
  over_a_cycle.smoothing_window = 50;
  const CaptureResult r = capture_cycle(trials, over_a_cycle);
  ASSERT_TRUE(r.cycle.smoothed);
  EXPECT_EQ(r.cycle.smoothed->window, 50);
  // The cycle and its own model are what they are without the option.
  EXPECT_EQ(r.cycle.sensors.mean, plain.cycle.sensors.mean);
  EXPECT_EQ(r.cycle.sensors.sigma, plain.cycle.sensors.sigma);
  for (int t = 0; t < 50; ++t) EXPECT_EQ(r.cycle.cycle.at(t), plain.cycle.cycle.at(t));
  // Over one period the swing of AccX averages out, and the noise by sqrt(50).
  double sigma_sum = 0.0;
  for (int t = 0; t < 50; ++t) {
    const auto k = static_cast<std::size_t>(t);
    EXPECT_NEAR(r.cycle.smoothed->model.mean[k][kAccX], 0.0, 0.03) << t;
    EXPECT_NEAR(r.cycle.smoothed->model.mean[k][kAccZ], 9.81, 0.03) << t;
    sigma_sum += r.cycle.smoothed->model.sigma[k][kAccZ];
  }
  EXPECT_GT(sigma_sum / 50, 0.5 * 0.2 / std::sqrt(50.0));
  EXPECT_LT(sigma_sum / 50, 1.5 * 0.2 / std::sqrt(50.0));
}

TEST(Capture, RefusesNoTrialsAndNoCycles) {
  EXPECT_THROW(capture_cycle({}, {}), InputError);
  std::vector<RecordedTrial> flat{synthetic_trial(1e9, 100, false, 1, 0.0)};
  EXPECT_THROW(capture_cycle(flat, {}), InputError);
}

CycleDirectory small_cycle() {
  std::vector<RecordedTrial> trials{synthetic_trial(50, 600, true, 1, 0.1)};
  return capture_cycle(trials, {}).cycle;
}

TEST(CycleDirectory, RoundTripsAndRefusesBrokenFiles) {
  const auto dir = testing::temp_dir("cycle-dir") / "cycle";
  const CycleDirectory c = small_cycle();
  save_cycle_directory(dir, c);
  const CycleDirectory back = load_cycle_directory(dir);
  ASSERT_EQ(back.cycle.T(), c.cycle.T());
  for (int t = 0; t < c.cycle.T(); ++t) EXPECT_EQ(back.cycle.at(t), c.cycle.at(t));
  EXPECT_EQ(back.sensors.mean, c.sensors.mean);

  const auto broken = testing::temp_dir("cycle-dir-broken");
  auto copy = [&](const std::string& name) {
    const auto d = broken / name;
    std::filesystem::copy(dir, d, std::filesystem::copy_options::recursive);
    return d;
  };
  const auto missing = copy("missing");
  std::filesystem::remove(missing / "sensor_model.csv");
  EXPECT_THROW(load_cycle_directory(missing), InputError);

  const auto truncated = copy("truncated");
  {
    std::string text = testing::read_file(truncated / "walk_cycle.csv");
    text.resize(text.size() / 2);
    std::ofstream(truncated / "walk_cycle.csv") << text;
  }
  EXPECT_THROW(load_cycle_directory(truncated), InputError);

  const auto column = copy("column");
  {
    std::string text = testing::read_file(column / "walk_cycle.csv");
    text.replace(text.find("LHipRoll_rad"), 12, "LHipRule_rad");
    std::ofstream(column / "walk_cycle.csv") << text;
  }
  try {
    load_cycle_directory(column);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LHipRoll_rad"), std::string::npos) << e.what();
  }

  const auto nan = copy("nan");
  {
    std::string text = testing::read_file(nan / "sensor_model.csv");
    const auto line = text.find('\n') + 1;
    const auto comma = text.find(',', line);
    text.replace(line, comma - line, "nan");
    std::ofstream(nan / "sensor_model.csv") << text;
  }
  EXPECT_THROW(load_cycle_directory(nan), InputError);
  EXPECT_THROW(load_cycle_directory(broken / "nowhere"), InputError);
}

TEST(Playback, RepeatsTheCycleExactly) {
  const CycleDirectory c = small_cycle();
  const int T = c.cycle.T();
  CyclePlayer player(c.cycle, c.cycle.timestep_s, {0.2, 0.0});  // no amplitude ramp
  SensorFrame frame;
  std::vector<JointArray<double>> commands;
  std::vector<int> positions;
  for (int k = 0; k < 10 + 3 * T; ++k) {
    commands.push_back(player.next(frame));
    positions.push_back(player.position());
  }
  const int first = 10;  // 0.2 s of blending at 20 ms
  ASSERT_EQ(positions[static_cast<std::size_t>(first)], 0);
  for (int k = first; k < first + 2 * T; ++k) {
    EXPECT_EQ(commands[static_cast<std::size_t>(k)], commands[static_cast<std::size_t>(k + T)])
        << k;
    EXPECT_EQ(positions[static_cast<std::size_t>(k)], (k - first) % T);
    EXPECT_EQ(commands[static_cast<std::size_t>(k)], c.cycle.at(k - first));
  }
}

TEST(Playback, KeepsTheCycleTimingAtTwelveMilliseconds) {
  const CycleDirectory c = small_cycle();
  CyclePlayer player(c.cycle, 0.012, {0.0, 0.0});
  SensorFrame frame;
  // 250 steps of 12 ms are three cycles of 1 s: the player is back at t = 0.
  ASSERT_NEAR(c.cycle.duration_s(), 1.0, 1e-9);
  const int steps = 250;
  JointArray<double> first = player.next(frame);
  JointArray<double> q{};
  for (int k = 0; k < steps; ++k) q = player.next(frame);
  for (std::size_t j = 0; j < q.size(); ++j) EXPECT_NEAR(q[j], first[j], 1e-9);
}

// Our Nao on carpet, one per seed.
RobotFactory sim_factory() {
  return [](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    SimConfig config;
    config.seed = seed;
    return std::make_unique<SimRobot>(builtin_nao_model(), config);
  };
}

TEST(Evaluation, IdenticalWithOneAndTwoThreads) {
  const CycleDirectory c = small_cycle();
  OpenLoopPolicy policy(c.cycle);
  const RobotFactory factory = sim_factory();
  EvaluationSpec spec;
  spec.trials = 3;
  spec.course_m = 0.5;
  spec.max_time_s = 6.0;
  spec.threads = 1;
  const EvaluationRun one = evaluate(policy, factory, spec);
  spec.threads = 2;
  const EvaluationRun two = evaluate(policy, factory, spec);
  ASSERT_EQ(one.evaluation.trials.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(one.evaluation.trials[i].distance_cm, two.evaluation.trials[i].distance_cm);
    EXPECT_EQ(one.evaluation.trials[i].time_s, two.evaluation.trials[i].time_s);
    EXPECT_EQ(one.evaluation.trials[i].fell, two.evaluation.trials[i].fell);
    EXPECT_EQ(trial_table(one.trials[i].record, TrialCsv::kPath).rows,
              trial_table(two.trials[i].record, TrialCsv::kPath).rows);
  }
}

// A controller that says what it did: every third cycle it moves the left foot forward by the
// cycle's number (mm) with its gate open; it never corrects otherwise.
class ScriptedCorrector : public CycleController {
 public:
  JointCommand step(const SensorFrame&) override {
    ++k_;
    const bool on = k_ % 3 == 0;
    C_ = on ? FootCorrection{static_cast<double>(k_), 0, 0, 0} : FootCorrection{};
    if (on) ++corrected_;
    return full_stiffness(JointArray<double>{});
  }
  int cycle_position() const override { return k_ % 10; }
  std::optional<long> corrected_cycles() const override { return corrected_; }
  std::optional<FootCorrection> foot_correction() const override { return C_; }
  std::optional<bool> gate_open() const override { return k_ % 3 == 0; }

 private:
  long k_ = 0, corrected_ = 0;
  FootCorrection C_;
};

// Stands still for the spec's time limit.
class StillRobot : public ObservedRobot {
 public:
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = time_s_ = reads_++ * 0.02;
    return f;
  }
  void write(const JointCommand&) override {}
  double cycle_s() const override { return 0.02; }
  Observation observe() const override {
    Observation o;
    o.time_s = time_s_;
    return o;
  }

 private:
  double time_s_ = 0.0;
  int reads_ = 0;
};

TEST(Evaluation, AFullRecordingSaysWhatThePolicyCorrectedEveryCycle) {
  EvaluationSpec spec;
  spec.max_time_s = 1.0;
  spec.record = TrialRecording::kFull;
  ScriptedCorrector corrector;
  StillRobot robot;
  const EvaluatedTrial trial = run_evaluation_trial(corrector, robot, spec, 1);
  const CsvTable t = trial_table(trial.record, TrialCsv::kFull);
  const auto& cols = t.columns;
  auto col = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    EXPECT_NE(it, cols.end()) << name;
    return static_cast<std::size_t>(it - cols.begin());
  };
  const std::size_t corrected = col("corrected"), gate = col("gate_open"),
                    left_x = col("correction_left_x_mm"), right_y = col("correction_right_y_mm");
  ASSERT_EQ(t.rows.size(), 50u);
  double corrected_rows = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& row = t.rows[i];
    const bool on = (i + 1) % 3 == 0;
    EXPECT_EQ(row[corrected], on ? 1.0 : 0.0) << i;
    EXPECT_EQ(row[gate], on ? 1.0 : 0.0) << i;
    EXPECT_EQ(row[left_x], on ? static_cast<double>(i + 1) : 0.0) << i;
    EXPECT_EQ(row[right_y], 0.0) << i;
    corrected_rows += row[corrected];
  }
  EXPECT_EQ(trial.result.corrected_cycles, std::optional<long>(static_cast<long>(corrected_rows)));

  // A policy that corrects nothing leaves the columns empty rather than claiming zeros.
  StillRobot still;
  WalkCycle wc;
  wc.timestep_s = 0.02;
  wc.commands.assign(4, JointArray<double>{});
  OpenLoopPolicy open(wc);
  const auto controller = open.start(0.02);
  const CsvTable o =
      trial_table(run_evaluation_trial(*controller, still, spec, 1).record, TrialCsv::kFull);
  ASSERT_FALSE(o.rows.empty());
  for (const std::string name : {"corrected", "gate_open", "correction_left_x_mm"}) {
    EXPECT_TRUE(std::isnan(o.rows.back()[col(name)])) << name;
  }
}

TEST(Evaluation, CountsTheControlCyclesAndNoCorrectionsForOpenLoop) {
  const CycleDirectory c = small_cycle();
  OpenLoopPolicy policy(c.cycle);
  const RobotFactory factory = sim_factory();
  EvaluationSpec spec;
  spec.trials = 1;
  spec.course_m = 0.5;
  spec.max_time_s = 2.0;
  spec.record = TrialRecording::kFull;
  const EvaluationRun run = evaluate(policy, factory, spec);
  const TrialResult& t = run.evaluation.trials.at(0);
  // One recorded row per control cycle the policy ran.
  EXPECT_EQ(t.control_cycles, static_cast<long>(run.trials.at(0).record.size()));
  EXPECT_GT(t.control_cycles, 50);
  EXPECT_FALSE(t.corrected_cycles.has_value());

  // evaluation.json keeps both, and refuses a count that cannot be.
  Evaluation e = run.evaluation;
  e.trials[0].corrected_cycles = 7;
  nlohmann::json j = evaluation_to_json(e, {});
  const Evaluation back = evaluation_from_json(j, "e.json");
  EXPECT_EQ(back.trials.at(0).control_cycles, t.control_cycles);
  EXPECT_EQ(back.trials.at(0).corrected_cycles, std::optional<long>(7));
  EXPECT_FALSE(evaluation_from_json(evaluation_to_json(run.evaluation, {}), "e.json")
                   .trials.at(0)
                   .corrected_cycles.has_value());
  j["trials"][0]["corrected_cycles"] = t.control_cycles + 1;
  try {
    evaluation_from_json(j, "e.json");
    FAIL() << "a count above the control cycles was accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("e.json: trial 0"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace gaitcoach
