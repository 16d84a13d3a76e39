#include "controller/evaluation/rescue.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "robot/error.hpp"
#include "robot/model.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::kCycle_s;
constexpr double kFall_s = 6.0;

// Walks forward at 0.1 m/s. On an odd seed it falls at kFall_s unless, between 2.5 s and 1.5 s
// before that, it was told to bend a knee other than the cycle's (any displacement of the feet
// does that); on an even seed it never falls.
class RescuableRobot : public ObservedRobot {
 public:
  explicit RescuableRobot(std::uint64_t seed) : falls_(seed % 2 == 1) {}
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = time_s_ = reads_++ * kCycle_s;
    return f;
  }
  void write(const JointCommand& c) override {
    const double knee = c.position_rad[LKneePitch];
    const bool off_cycle =
        std::abs(knee - 0.6) > 1e-3 && std::abs(knee - 0.7) > 1e-3 && std::abs(knee - 0.8) > 1e-3;
    if (off_cycle && time_s_ >= kFall_s - 2.5 && time_s_ <= kFall_s - 1.5) falls_ = false;
  }
  double cycle_s() const override { return kCycle_s; }
  Observation observe() const override {
    Observation o;
    o.time_s = time_s_;
    o.torso_position_m = {0.1 * time_s_, 0.0, 0.3};
    o.fallen = falls_ && time_s_ >= kFall_s;
    return o;
  }

 private:
  bool falls_;
  double time_s_ = 0.0;
  int reads_ = 0;
};

RescueSpec small_spec(int threads) {
  RescueSpec s;
  s.trials.trials = 4;
  s.trials.seed = 1;  // seeds 1 and 3 fall
  s.trials.course_m = 1.5;
  s.trials.threads = threads;
  s.leads_s = {3.0, 2.0, 1.0, 0.5};
  s.shifts = {{"forward 20 mm", {20, 0, 20, 0}}, {"left 10 mm", {0, 10, 0, 10}}};
  s.saved_after_s = 5.0;
  return s;
}

RobotFactory rescuable_factory() {
  return [](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    return std::make_unique<RescuableRobot>(seed);
  };
}

TEST(Rescue, ReplaysEachFallWithEachShiftAndFindsWhichCameInTime) {
  const NaoKinematics kinematics(builtin_nao_model());
  const RescueSpec spec = small_spec(1);
  const auto trials =
      probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), spec);
  ASSERT_EQ(trials.size(), 4u);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const bool odd = (spec.trials.seed + i) % 2 == 1;
    EXPECT_EQ(trials[i].plain.fell, odd) << i;
    EXPECT_EQ(trials[i].tries.size(), odd ? 8u : 0u) << i;
    if (odd) {
      EXPECT_NEAR(trials[i].plain.time_s, kFall_s, 1e-9);
    }
    for (const auto& t : trials[i].tries) {
      // The displacement, held 1.5 s after a 0.2 s ramp, reaches into the window 2.5..1.5 s
      // before the fall only when it starts 2 or 3 s before it.
      EXPECT_EQ(t.saved, t.lead_s >= 2.0) << t.shift << " at " << t.lead_s << " s";
      EXPECT_EQ(t.result.fell, !t.saved);
      if (t.saved) {
        // Stopped saved_after_s past the original fall, or at the end of the course.
        EXPECT_GE(t.result.time_s, std::min(kFall_s + spec.saved_after_s, 14.9) - 1e-9);
      }
    }
  }
  const auto j = to_json(trials, spec);
  EXPECT_EQ(j["falls"], 2);
  for (const auto& s : j["saved"]) {
    EXPECT_EQ(s["saved"], s["lead_s"].get<double>() >= 2.0 ? 2 : 0) << s.dump();
    EXPECT_EQ(s["of"], 2);
  }
}

TEST(Rescue, IsTheSameAtAnyThreadCount) {
  const NaoKinematics kinematics(builtin_nao_model());
  const auto one = to_json(
      probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), small_spec(1)),
      small_spec(1));
  auto two_spec = small_spec(3);
  const auto two = to_json(
      probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), two_spec),
      small_spec(1));
  EXPECT_EQ(one.dump(), two.dump());
}

TEST(Rescue, RefusesABadSpec) {
  const NaoKinematics kinematics(builtin_nao_model());
  auto bad = small_spec(1);
  bad.leads_s = {};
  EXPECT_THROW(probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), bad),
               InputError);
  bad = small_spec(1);
  bad.leads_s = {1.0, -0.5};
  EXPECT_THROW(probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), bad),
               InputError);
  bad = small_spec(1);
  bad.shifts = {};
  EXPECT_THROW(probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), bad),
               InputError);
  bad = small_spec(1);
  bad.hold_s = -1.0;
  EXPECT_THROW(probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), bad),
               InputError);
  bad = small_spec(1);
  bad.saved_after_s = 0.0;
  EXPECT_THROW(probe_rescues(testing::tiny_cycle(kCycle_s), kinematics, rescuable_factory(), bad),
               InputError);
  EXPECT_THROW(probe_rescues(WalkCycle{}, kinematics, rescuable_factory(), small_spec(1)),
               InputError);
}

TEST(CliRescue, NamesABadLeadOrShiftAndWritesNothing) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::temp_dir("cli_rescue");
  CycleDirectory cycle;
  cycle.cycle = testing::tiny_cycle(kCycle_s);
  cycle.sensors.mean.assign(4, {});
  cycle.sensors.sigma.assign(4, {});
  save_cycle_directory(dir / "cycle", cycle);
  const std::string head =
      "rescue --cycle " + (dir / "cycle").string() + " --out " + (dir / "out").string() + " ";
  for (const auto& [flags, named] :
       {std::pair{"--leads 3,x", "'x' in '3,x'"}, std::pair{"--leads 2,-1", "--leads"},
        std::pair{"--shift ahead", "NAME=LX,LY,RX,RY"},
        std::pair{"--shift ahead=1,2,3", "four numbers"}, std::pair{"--hold -1", "--hold"}}) {
    const auto r = testing::run_gaitcoach(head + flags);
    EXPECT_EQ(r.status, 2) << flags;
    EXPECT_THAT(r.err, ::testing::HasSubstr(named)) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << flags;
  }
}

}  // namespace
}  // namespace gaitcoach
