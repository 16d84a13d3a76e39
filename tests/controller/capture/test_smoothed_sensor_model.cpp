#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "controller/advice/advice_session.hpp"
#include "controller/cycle/sensor_channels.hpp"
#include "controller/cycle/sensor_smoother.hpp"
#include "controller/policy/policy_factory.hpp"
#include "robot/error.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

constexpr int kModelT = 4;

// A watched trial: `cycles` passes of a T = 4 cycle, one row per control cycle, AccX reading
// `acc_x(row)`, every other channel 0, no fall.
EvaluatedTrial watched(int cycles, const std::function<double(int)>& acc_x) {
  EvaluatedTrial trial;
  trial.recording = TrialRecording::kFull;
  for (int row = 0; row < cycles * kModelT; ++row) {
    TrialRecord r;
    r.cycle = row;
    r.time_s = 0.02 * row;
    r.t = row % kModelT;
    r.sensors[kAccX] = acc_x(row);
    trial.record.push_back(r);
  }
  trial.result.fell = false;
  trial.result.time_s = 0.02 * cycles * kModelT;
  return trial;
}

TEST(SmoothedSensorModel, IsTheModelOfTheRunningMeanTheControllerSees) {
  // AccX swings 0, 4, 0, 4, ... with the step; the trials differ by an offset.
  std::vector<EvaluatedTrial> trials;
  for (double offset : {-1.0, 0.0, 1.0}) {
    trials.push_back(watched(6, [offset](int row) { return offset + (row % 2 ? 4.0 : 0.0); }));
  }
  const SensorModel raw = fit_sensor_model(trials, kModelT, 0.0);
  const SensorModel smoothed = fit_sensor_model(trials, kModelT, 0.0, 2);
  // Four full cycles a trial (the first two passes are the entry and the player's ramp):
  // offsets -1, 0, 1 four times each at every t.
  const double sigma = std::sqrt(8.0 / 11.0);
  // Smoothed over two rows, the first row after the ramp is left out too (its window still
  // holds a ramp reading): three at t = 0.
  const double sigma_t0 = std::sqrt(6.0 / 8.0);
  for (int t = 0; t < kModelT; ++t) {
    const auto k = static_cast<std::size_t>(t);
    // Unsmoothed: the swing itself at each position.
    EXPECT_DOUBLE_EQ(raw.mean[k][kAccX], t % 2 ? 4.0 : 0.0);
    EXPECT_NEAR(raw.sigma[k][kAccX], sigma, 1e-12);
    // Over two control cycles the swing averages out; what is left is the trials' offset.
    EXPECT_NEAR(smoothed.mean[k][kAccX], 2.0, 1e-12);
    EXPECT_NEAR(smoothed.sigma[k][kAccX], t == 0 ? sigma_t0 : sigma, 1e-12);
  }
  // The same numbers a SensorSmoother gives over one trial's readings.
  SensorSmoother smoother(2);
  std::array<double, kSensorChannelCount> reading{};
  for (int row = 0; row < 8; ++row) {
    reading[kAccX] = row % 2 ? 4.0 : 0.0;
    smoother.add(reading);
  }
  EXPECT_DOUBLE_EQ(smoother.mean()[kAccX], 2.0);
  EXPECT_THROW(fit_sensor_model(trials, kModelT, 0.0, 0), InputError);
}

CycleDirectory small_smoothed_cycle() {
  CycleDirectory c;
  c.cycle = testing::synthetic_walk_cycle(kModelT);
  c.sensors.mean.assign(kModelT, {});
  c.sensors.sigma.assign(kModelT, {});
  for (auto& s : c.sensors.sigma) s.fill(1.0);
  return c;
}

TEST(SmoothedSensorModel, TravelsWithTheCycleDirectory) {
  const auto base = testing::temp_dir("smoothed-cycle");
  CycleDirectory c = small_smoothed_cycle();
  save_cycle_directory(base / "plain", c);
  EXPECT_FALSE(load_cycle_directory(base / "plain").smoothed);

  SensorModel m = c.sensors;
  for (auto& s : m.sigma) s.fill(0.25);
  m.mean[2][kAccY] = -0.5;
  c.smoothed = SmoothedSensorModel{50, m};
  save_cycle_directory(base / "smoothed", c);
  const CycleDirectory back = load_cycle_directory(base / "smoothed");
  ASSERT_TRUE(back.smoothed);
  EXPECT_EQ(back.smoothed->window, 50);
  EXPECT_EQ(back.smoothed->model.mean, m.mean);
  EXPECT_EQ(back.smoothed->model.sigma, m.sigma);
  EXPECT_EQ(back.sensors.sigma, c.sensors.sigma);
  // Saved again without it (an advised copy of a cycle, say), the file and its entry go.
  CycleDirectory copy = back;
  copy.smoothed.reset();
  save_cycle_directory(base / "copy", copy);
  EXPECT_FALSE(load_cycle_directory(base / "copy").smoothed);
  EXPECT_FALSE(std::filesystem::exists(base / "copy" / "smoothed_sensor_model.csv"));

  // Broken: a window that is no window, a missing file. Named, refused.
  std::filesystem::copy(base / "smoothed", base / "window",
                        std::filesystem::copy_options::recursive);
  {
    std::string text = testing::read_file(base / "window" / "cycle.json");
    text.replace(text.find("\"window\": 50"), 12, "\"window\": -3");
    std::ofstream(base / "window" / "cycle.json") << text;
  }
  try {
    load_cycle_directory(base / "window");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cycle.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
  }
  std::filesystem::copy(base / "smoothed", base / "missing",
                        std::filesystem::copy_options::recursive);
  std::filesystem::remove(base / "missing" / "smoothed_sensor_model.csv");
  try {
    load_cycle_directory(base / "missing");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("smoothed_sensor_model.csv"), std::string::npos)
        << e.what();
  }
}

TEST(SmoothedSensorModel, TheGateComparesSWithTheModelOfItsOwnSmoothing) {
  CycleDirectory c = small_smoothed_cycle();
  // A short running mean: the cycle's own model.
  EXPECT_EQ(&gate_model(c, SensorSmoother::kDefaultWindow), &c.sensors);
  EXPECT_EQ(&gate_model(c, 1), &c.sensors);
  // A long one needs the model of readings smoothed so.
  try {
    gate_model(c, 50);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("50"), std::string::npos) << e.what();
  }
  c.smoothed = SmoothedSensorModel{50, c.sensors};
  EXPECT_EQ(&gate_model(c, 50), &c.smoothed->model);
  EXPECT_THROW(gate_model(c, 40), InputError);
}

}  // namespace
}  // namespace gaitcoach
