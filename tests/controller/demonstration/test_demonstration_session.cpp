#include "controller/demonstration/demonstration_session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "robot/error.hpp"
#include "robot/foot_correction.hpp"
#include "robot/hip_correction.hpp"
#include "robot/model.hpp"
#include "teacher_bot/bot_teacher.hpp"
#include "tests/support/cycle_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

using testing::kCycle_s;

using testing::bent_legs;

DemonstrateSpec spec_for(double minutes) {
  DemonstrateSpec s;
  s.minutes = minutes;
  s.seed = 40;
  s.playback.blend_s = 0.0;  // straight into the cycle: every cycle is recorded
  s.playback.ramp_cycles = 0.0;
  return s;
}

// What the fake robots of one recording saw and were told.
struct FakeLog {
  std::vector<std::uint64_t> seeds;
  std::vector<std::vector<JointArray<double>>> written;  // per robot
  std::vector<std::vector<std::array<double, 2>>> acc;   // per robot, per read
};

// A robot that walks forward at 0.1 m/s, reads a seeded wavy accelerometer and falls over at
// its `fall_read`-th read (never when 0). Rolls a little, seeded, for the bot teacher to see.
class WavyRobot : public ObservedRobot {
 public:
  WavyRobot(std::uint64_t seed, int fall_read, FakeLog& log)
      : rng_(seed), fall_read_(fall_read), log_(log), index_(log.written.size()) {
    log.seeds.push_back(seed);
    log.written.emplace_back();
    log.acc.emplace_back();
  }
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = 10.0 + reads_ * kCycle_s;  // a clock that does not start at zero
    std::normal_distribution<double> noise(0.0, 0.3);
    f.accelerometer_mps2 = {std::sin(reads_ * 0.3) + noise(rng_), noise(rng_), 9.81};
    roll_rad_ = 0.5 * roll_rad_ + std::normal_distribution<double>(0.0, 0.1)(rng_);
    log_.acc[index_].push_back({f.accelerometer_mps2[0], f.accelerometer_mps2[1]});
    time_s_ = f.time_s;
    ++reads_;
    return f;
  }
  void write(const JointCommand& c) override { log_.written[index_].push_back(c.position_rad); }
  double cycle_s() const override { return kCycle_s; }
  Observation observe() const override {
    Observation o;
    o.time_s = time_s_;
    o.torso_position_m = {0.1 * (time_s_ - 10.0), 0.0, 0.3};
    o.torso_roll_rad = roll_rad_;
    o.fallen = fall_read_ > 0 && reads_ >= fall_read_;
    return o;
  }

 private:
  std::mt19937_64 rng_;
  int fall_read_;
  FakeLog& log_;
  std::size_t index_;
  int reads_ = 0;
  double time_s_ = 10.0;
  double roll_rad_ = 0.0;
};

RobotFactory fake_factory(FakeLog& log, int fall_read) {
  return [&log, fall_read](std::uint64_t seed) -> std::unique_ptr<ObservedRobot> {
    return std::make_unique<WavyRobot>(seed, fall_read, log);
  };
}

// Gives a correction that depends on what it saw and when, and remembers its calls.
class ScriptedTeacher : public Teacher {
 public:
  void reset(std::uint64_t seed) override { resets.push_back(seed); }
  FootCorrection correct(const Observation& seen, double time_s) override {
    seen_x_m.push_back(seen.torso_position_m.x());
    return {10.0 * time_s, -5.0, 100.0 * seen.torso_position_m.x(), 2.0};
  }
  std::string name() const override { return "scripted"; }
  std::vector<std::uint64_t> resets;
  std::vector<double> seen_x_m;
};

const NaoKinematics& kinematics() {
  static const NaoKinematics k(builtin_nao_model());
  return k;
}

TEST(Demonstrate, RecordsOnePointPerCycleWithTheTeachersCorrection) {
  FakeLog log;
  ScriptedTeacher teacher;
  const WalkCycle cycle = testing::tiny_cycle(kCycle_s);
  // Falls at the 26th read (0.5 s into a run): two runs fill 0.99 simulated seconds, the
  // second falling before the session ends.
  const auto rec = record_demonstrations(cycle, fake_factory(log, 26), teacher, kinematics(),
                                         spec_for(0.99 / 60.0));
  ASSERT_EQ(rec.runs.size(), 2u);
  ASSERT_EQ(rec.demonstrations.size(), 50u);
  EXPECT_EQ(rec.falls(), 2);
  EXPECT_EQ(log.seeds, (std::vector<std::uint64_t>{40, 41}));
  EXPECT_EQ(teacher.resets, log.seeds);

  for (std::size_t i = 0; i < rec.demonstrations.size(); ++i) {
    const Demonstration& d = rec.demonstrations.points[i];
    const int run = static_cast<int>(i / 25), k = static_cast<int>(i % 25);
    EXPECT_EQ(d.session, 0);
    EXPECT_EQ(d.run, run);
    EXPECT_EQ(d.t, k % cycle.T());
    EXPECT_NEAR(d.time_s, k * kCycle_s, 1e-9);
    EXPECT_NEAR(d.time_to_fall_s, 0.5 - k * kCycle_s, 1e-9);
    // C is what the teacher said, given what it saw.
    EXPECT_NEAR(d.correction.left_x_mm, 10.0 * d.time_s, 1e-9);
    EXPECT_EQ(d.correction.left_y_mm, -5.0);
    EXPECT_NEAR(d.correction.right_x_mm, 100.0 * 0.1 * d.time_s, 1e-9);
    // S is the running mean of the last five readings.
    std::array<double, 2> mean{};
    const int from = std::max(0, k - 4);
    for (int j = from; j <= k; ++j) {
      mean[0] += log.acc[run][j][0] / (k - from + 1);
      mean[1] += log.acc[run][j][1] / (k - from + 1);
    }
    EXPECT_NEAR(d.sensors[0], mean[0], 1e-12);
    EXPECT_NEAR(d.sensors[1], mean[1], 1e-12);
    // The robot was told wc(t) with the feet moved by C.
    const auto expected = apply_foot_correction(kinematics(), cycle.at(d.t), d.correction);
    ASSERT_EQ(log.written[run].size(), 25u);
    for (Joint j : {LHipRoll, LHipPitch, LKneePitch, RAnklePitch, RAnkleRoll}) {
      EXPECT_NEAR(log.written[run][k][j], expected[j], 1e-9) << joint_name(j);
    }
  }
  EXPECT_EQ(rec.runs[0].points, 25);
  EXPECT_TRUE(rec.runs[1].fell);
  EXPECT_NEAR(rec.runs[1].fall_time_s, 0.5, 1e-9);
  EXPECT_NEAR(rec.runs[0].distance_m, 0.05, 1e-9);
}

TEST(Demonstrate, AFallStartsAFreshRunUntilTheSessionIsUsedUp) {
  FakeLog log;
  ScriptedTeacher teacher;
  DemonstrateSpec spec = spec_for(0.095);  // 5.7 simulated seconds each
  spec.sessions = 2;
  const auto rec = record_demonstrations(testing::tiny_cycle(kCycle_s), fake_factory(log, 51),
                                         teacher, kinematics(), spec);
  // Each run falls after one second: five falls and the start of a sixth run per session, on
  // consecutive seeds.
  ASSERT_EQ(rec.runs.size(), 12u);
  for (std::size_t i = 0; i < rec.runs.size(); ++i) {
    EXPECT_EQ(rec.runs[i].session, static_cast<int>(i / 6));
    EXPECT_EQ(rec.runs[i].run, static_cast<int>(i % 6));
    EXPECT_EQ(rec.runs[i].seed, 40 + i);
    EXPECT_EQ(rec.runs[i].fell, i % 6 != 5);
  }
  EXPECT_EQ(rec.falls(), 10);
  double used_s = 0;
  for (const auto& r : rec.runs) used_s += r.session == 0 ? r.duration_s : 0.0;
  EXPECT_NEAR(used_s, 5.7, kCycle_s + 1e-9);
  // Points of the run cut short by the session's end never fell.
  EXPECT_EQ(rec.demonstrations.points.back().time_to_fall_s, kNoFall);
  EXPECT_LT(rec.demonstrations.points.front().time_to_fall_s, 1.0 + 1e-9);
}

TEST(Demonstrate, ARunThatDoesNotFallEndsWithTheSessionOrTheField) {
  FakeLog log;
  ScriptedTeacher teacher;
  const auto timed = record_demonstrations(testing::tiny_cycle(kCycle_s), fake_factory(log, 0),
                                           teacher, kinematics(), spec_for(1.21 / 60));
  ASSERT_EQ(timed.runs.size(), 1u);
  EXPECT_FALSE(timed.runs[0].fell);
  EXPECT_EQ(timed.demonstrations.size(), 61u);  // 0 s to 1.2 s
  for (const auto& d : timed.demonstrations.points) EXPECT_EQ(d.time_to_fall_s, kNoFall);

  DemonstrateSpec field = spec_for(0.05);  // 3 s, but the field ends after 1 s at 0.1 m/s
  field.course_m = 0.1;
  const auto short_field = record_demonstrations(
      testing::tiny_cycle(kCycle_s), fake_factory(log, 0), teacher, kinematics(), field);
  ASSERT_EQ(short_field.runs.size(), 3u);
  EXPECT_TRUE(short_field.runs[0].reached_course_end);
  EXPECT_EQ(short_field.falls(), 0);
}

TEST(Demonstrate, IsDeterministicForASeed) {
  auto record = [](std::uint64_t seed) {
    FakeLog log;
    BotTeacher teacher;
    DemonstrateSpec spec = spec_for(0.05);
    spec.seed = seed;
    return record_demonstrations(testing::tiny_cycle(kCycle_s), fake_factory(log, 40), teacher,
                                 kinematics(), spec);
  };
  auto flat = [](const DemonstrationRecording& r) {
    std::vector<double> v;
    for (const auto& d : r.demonstrations.points) {
      v.insert(v.end(), {static_cast<double>(d.t), d.sensors[0], d.sensors[1], d.time_s,
                         static_cast<double>(d.run)});
      for (double c : d.correction.as_array()) v.push_back(c);
    }
    return v;
  };
  const auto a = flat(record(3));
  EXPECT_EQ(a, flat(record(3)));
  EXPECT_NE(a, flat(record(4)));
  bool corrected = false;
  for (double x : a) corrected = corrected || x != 0;
  EXPECT_TRUE(corrected);
}

// Gives hip offsets that depend on what it saw and when.
class ScriptedJointTeacher : public HipTeacher {
 public:
  void reset(std::uint64_t seed) override { resets.push_back(seed); }
  HipCorrection correct(const Observation& seen, double time_s) override {
    return {0.1 * time_s, -0.05, seen.torso_position_m.x(), 0.02};
  }
  std::string name() const override { return "scripted"; }
  std::vector<std::uint64_t> resets;
};

TEST(Demonstrate, ThroughTheJointsTheTeachersHipOffsetsAreAddedAndRecorded) {
  FakeLog log, feet_log;
  ScriptedJointTeacher teacher;
  const WalkCycle cycle = testing::tiny_cycle(kCycle_s);
  const auto rec =
      record_joint_demonstrations(cycle, fake_factory(log, 26), teacher, spec_for(0.99 / 60.0));
  // The same runs as through the feet: seeds, falls, points, S.
  ScriptedTeacher feet_teacher;
  const auto feet = record_demonstrations(cycle, fake_factory(feet_log, 26), feet_teacher,
                                          kinematics(), spec_for(0.99 / 60.0));
  ASSERT_EQ(rec.runs.size(), 2u);
  ASSERT_EQ(rec.demonstrations.size(), 50u);
  EXPECT_EQ(rec.falls(), 2);
  EXPECT_EQ(log.seeds, feet_log.seeds);
  EXPECT_EQ(teacher.resets, log.seeds);
  for (std::size_t i = 0; i < rec.demonstrations.size(); ++i) {
    const HipDemonstration& d = rec.demonstrations[i];
    const Demonstration& f = feet.demonstrations.points[i];
    const int run = static_cast<int>(i / 25), k = static_cast<int>(i % 25);
    EXPECT_EQ(d.t, f.t);
    EXPECT_EQ(d.run, run);
    EXPECT_EQ(d.sensors, f.sensors);
    EXPECT_EQ(d.time_s, f.time_s);
    EXPECT_EQ(d.time_to_fall_s, f.time_to_fall_s);
    EXPECT_NEAR(d.correction.left_roll_rad, 0.1 * d.time_s, 1e-12);
    EXPECT_EQ(d.correction.left_pitch_rad, -0.05);
    EXPECT_NEAR(d.correction.right_roll_rad, 0.1 * d.time_s, 1e-9);  // the torso's x
    // The robot was told wc(t) with the offsets on the four hip joints, nothing else changed.
    const JointArray<double> wc = cycle.at(d.t);
    const auto& told = log.written[run][k];
    for (const auto& info : joint_table()) {
      const Joint j = info.joint;
      const bool hip = j == LHipRoll || j == LHipPitch || j == RHipRoll || j == RHipPitch;
      double offset = 0.0;
      if (j == LHipRoll) offset = d.correction.left_roll_rad;
      if (j == LHipPitch) offset = d.correction.left_pitch_rad;
      if (j == RHipRoll) offset = d.correction.right_roll_rad;
      if (j == RHipPitch) offset = d.correction.right_pitch_rad;
      EXPECT_NEAR(told[j], hip ? std::clamp(wc[j] + offset, info.lower_rad, info.upper_rad) : wc[j],
                  1e-12)
          << joint_name(j);
    }
  }
  EXPECT_EQ(rec.runs[0].points, 25);
}

TEST(Demonstrate, HipOffsetsStayWithinTheJointsLimits) {
  const JointArray<double> q = testing::tiny_cycle(kCycle_s).at(0);
  const JointArray<double> out = apply_hip_correction(q, {10.0, -10.0, -10.0, 10.0});
  EXPECT_EQ(out[LHipRoll], joint_info(LHipRoll).upper_rad);
  EXPECT_EQ(out[LHipPitch], joint_info(LHipPitch).lower_rad);
  EXPECT_EQ(out[RHipRoll], joint_info(RHipRoll).lower_rad);
  EXPECT_EQ(out[RHipPitch], joint_info(RHipPitch).upper_rad);
  for (Joint j : {LKneePitch, RAnklePitch, LAnkleRoll, LShoulderRoll}) EXPECT_EQ(out[j], q[j]);
  EXPECT_EQ(apply_hip_correction(q, {}), q);
}

TEST(Demonstrate, RefusesAnEmptyCycleOrABadSpec) {
  FakeLog log;
  ScriptedTeacher teacher;
  EXPECT_THROW(
      record_demonstrations(WalkCycle{}, fake_factory(log, 0), teacher, kinematics(), spec_for(1)),
      InputError);
  DemonstrateSpec bad = spec_for(0);
  EXPECT_THROW(record_demonstrations(testing::tiny_cycle(kCycle_s), fake_factory(log, 0), teacher,
                                     kinematics(), bad),
               InputError);
  bad = spec_for(1);
  bad.smoothing_window = 0;
  EXPECT_THROW(record_demonstrations(testing::tiny_cycle(kCycle_s), fake_factory(log, 0), teacher,
                                     kinematics(), bad),
               InputError);
}

// `gaitcoach demonstrate` as a user runs it, on the simulated Nao, for a few seconds.
TEST(CliDemonstrate, WritesADemonstrationDirectory) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::temp_dir("cli_demonstrate");
  CycleDirectory cycle;
  cycle.cycle.timestep_s = kCycle_s;
  for (int t = 0; t < 50; ++t)
    cycle.cycle.commands.push_back(bent_legs(0.7 + 0.1 * std::sin(t * 0.126)));
  cycle.sensors.mean.assign(50, {});
  cycle.sensors.sigma.assign(50, {});
  save_cycle_directory(dir / "cycle", cycle);

  const auto r = testing::run_gaitcoach(
      "demonstrate --cycle " + (dir / "cycle").string() +
      " --minutes 0.05 --sessions 1 --seed 3 --watch 1 --teacher-param lean_s=2.5 --out " +
      (dir / "demo").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("points"));
  const DemoDirectory demo = load_demo_directory(dir / "demo");
  EXPECT_EQ(resolved_cycle_dir(dir / "demo", demo).lexically_normal(),
            (dir / "cycle").lexically_normal());
  EXPECT_GT(demo.demonstrations.size(), 50u);
  for (const auto& d : demo.demonstrations.points) EXPECT_LT(d.t, 50);
  EXPECT_EQ(demo.info["teacher"], "bot");
  EXPECT_EQ(demo.info["teacher_parameters"]["gamma_mm_per_rad"], 50.0);
  EXPECT_EQ(demo.info["teacher_parameters"]["lean_s"], 2.5);
  // It watched one run first: it knows the walk's lean.
  EXPECT_THAT(r.out, ::testing::HasSubstr("watched 1 run(s)"));
  EXPECT_EQ(demo.info["teacher_watch"]["runs"], 1);
  EXPECT_EQ(demo.info["teacher_watch"]["first_seed"], 3 + 1000000);
  EXPECT_GT(demo.info["teacher_watch"]["walking_s"].get<double>(), 0.0);
  EXPECT_TRUE(demo.info["teacher_parameters"]["lean_reference_pitch_rad"].is_number())
      << demo.info["teacher_parameters"].dump();
  EXPECT_EQ(demo.info["points"], demo.demonstrations.size());
  EXPECT_TRUE(demo.info.contains("run_log"));
  EXPECT_EQ(demo.info["interface"], "feet");

  // Through the joints (the AAMAS interface): hip offsets, in their own file.
  const auto joints = testing::run_gaitcoach(
      "demonstrate --interface joints --cycle " + (dir / "cycle").string() +
      " --minutes 0.05 --sessions 1 --seed 3 --watch 1 --teacher-param lean_pitch_joint_gain=0.5 "
      "--out " +
      (dir / "joint-demo").string());
  ASSERT_EQ(joints.status, 0) << joints.err;
  EXPECT_THAT(joints.out, ::testing::HasSubstr("joint_demonstrations.csv"));
  const DemoDirectory joint_demo = load_demo_directory(dir / "joint-demo");
  EXPECT_EQ(joint_demo.interface, DemoInterface::kJoints);
  EXPECT_EQ(joint_demo.info["interface"], "joints");
  EXPECT_GT(joint_demo.joint_demonstrations.size(), 50u);
  EXPECT_TRUE(joint_demo.demonstrations.points.empty());
  EXPECT_EQ(joint_demo.info["points"], joint_demo.joint_demonstrations.size());
  EXPECT_EQ(joint_demo.info["teacher_parameters"]["lean_pitch_joint_gain"], 0.5);
  EXPECT_FALSE(joint_demo.info["teacher_parameters"].contains("gamma_mm_per_rad"));
  EXPECT_FALSE(fs::exists(dir / "joint-demo" / "demonstrations.csv"));
  // The feet interface's flags mean nothing there and are refused, as is a fast gain.
  for (const std::string flag :
       {"--gamma 40", "--teacher-gain 100", "--teacher-param pitch_gain_mm_per_rad=100"}) {
    const auto bad = testing::run_gaitcoach("demonstrate --interface joints --cycle " +
                                            (dir / "cycle").string() + " " + flag + " --out " +
                                            (dir / "nothing").string());
    EXPECT_EQ(bad.status, 2) << flag;
    EXPECT_THAT(bad.err, ::testing::StartsWith("error:")) << flag;
    EXPECT_FALSE(fs::exists(dir / "nothing")) << flag;
  }
  const auto unknown =
      testing::run_gaitcoach("demonstrate --interface hands --cycle " + (dir / "cycle").string() +
                             " --out " + (dir / "nothing").string());
  EXPECT_EQ(unknown.status, 2);
  EXPECT_THAT(unknown.err, ::testing::HasSubstr("hands"));

  const auto missing =
      testing::run_gaitcoach("demonstrate --minutes 1 --out " + (dir / "nothing").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_THAT(missing.err, ::testing::StartsWith("error:"));
  EXPECT_THAT(missing.err, ::testing::HasSubstr("--cycle"));
  const auto absent = testing::run_gaitcoach("demonstrate --cycle " + (dir / "absent").string() +
                                             " --out " + (dir / "nothing").string());
  EXPECT_EQ(absent.status, 2);
  EXPECT_FALSE(fs::exists(dir / "nothing"));
  // The teacher's rule from the command line: a negative gain is refused before any simulation.
  const auto negative =
      testing::run_gaitcoach("demonstrate --cycle " + (dir / "cycle").string() +
                             " --teacher-gain -5 --out " + (dir / "nothing").string());
  EXPECT_EQ(negative.status, 2) << negative.err;
  EXPECT_THAT(negative.err, ::testing::StartsWith("error:"));
  EXPECT_FALSE(fs::exists(dir / "nothing"));
  // --teacher-param: an unknown option and a value that is no number are named.
  for (const auto& [flag, named] :
       {std::pair{"lean_gain=3", "'lean_gain'"}, std::pair{"lean_s=fast", "'fast' is not a number"},
        std::pair{"lean_s", "NAME=NUMBER"}}) {
    const auto bad =
        testing::run_gaitcoach("demonstrate --cycle " + (dir / "cycle").string() +
                               " --teacher-param " + flag + " --out " + (dir / "nothing").string());
    EXPECT_EQ(bad.status, 2) << flag;
    EXPECT_THAT(bad.err, ::testing::HasSubstr(named)) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "nothing"));
  }
}

}  // namespace
}  // namespace gaitcoach
