// The one trial loop: where each stop comes in a control cycle, what the observers are shown,
// and what is written.
#include "controller/loop/trial_loop.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// Counts its reads, keeps what is written to it, and can be watched.
class CountingRobot : public ObservedRobot {
 public:
  SensorFrame read() override {
    SensorFrame f;
    f.time_s = 0.02 * static_cast<double>(reads++);
    return f;
  }
  void write(const JointCommand& c) override { written.push_back(c.position_rad[LKneePitch]); }
  double cycle_s() const override { return 0.02; }
  Observation observe() const override {
    ++observed;
    Observation o;
    o.time_s = 0.02 * static_cast<double>(reads - 1);
    return o;
  }

  int reads = 0;
  mutable int observed = 0;
  std::vector<double> written;
};

// Commands the knee to the number of its step.
class StepCounter : public CycleController {
 public:
  JointCommand step(const SensorFrame&) override {
    JointCommand c;
    c.position_rad[LKneePitch] = static_cast<double>(++steps);
    return c;
  }
  int steps = 0;
};

// Ends at cycle `at`, at the place `where` names.
class StopAt : public StopRule {
 public:
  StopAt(std::string where, long at) : where_(std::move(where)), at_(at) {}
  bool stop_before_read(long index) override { return where_ == "before_read" && index == at_; }
  bool stop_after_read(const LoopCycle& c) override {
    return where_ == "after_read" && c.index == at_;
  }
  bool stop_before_write(const LoopCycle& c) override {
    return where_ == "before_write" && c.index == at_;
  }
  bool stop_after_write(const LoopCycle& c) override {
    return where_ == "after_write" && c.index == at_;
  }

 private:
  std::string where_;
  long at_;
};

struct LoopRun {
  long written = 0;
  int reads = 0, steps = 0;
  std::vector<std::pair<long, bool>> shown;  // index, written
};

LoopRun run(const std::string& where) {
  CountingRobot robot;
  StepCounter controller;
  StopAt stop(where, 3);
  LoopRun r;
  r.written = run_trial_loop(robot, controller, stop, {[&r](const LoopCycle& c) {
                               r.shown.push_back({c.index, c.written});
                             }});
  r.reads = robot.reads;
  r.steps = controller.steps;
  EXPECT_EQ(static_cast<long>(robot.written.size()), r.written);
  for (std::size_t i = 0; i < robot.written.size(); ++i) EXPECT_EQ(robot.written[i], i + 1.0);
  EXPECT_EQ(robot.observed, 0);  // not watched
  return r;
}

TEST(TrialLoop, EachStopEndsTheCycleAtItsPlace) {
  const LoopRun before_read = run("before_read");
  EXPECT_EQ(before_read.reads, 3);
  EXPECT_EQ(before_read.written, 3);
  ASSERT_EQ(before_read.shown.size(), 3u);

  const LoopRun after_read = run("after_read");
  EXPECT_EQ(after_read.reads, 4);
  EXPECT_EQ(after_read.steps, 3);
  EXPECT_EQ(after_read.written, 3);
  ASSERT_EQ(after_read.shown.size(), 4u);
  EXPECT_EQ(after_read.shown.back(), std::make_pair(3L, false));

  const LoopRun before_write = run("before_write");
  EXPECT_EQ(before_write.reads, 4);
  EXPECT_EQ(before_write.steps, 4);
  EXPECT_EQ(before_write.written, 3);
  EXPECT_EQ(before_write.shown.back(), std::make_pair(3L, false));

  const LoopRun after_write = run("after_write");
  EXPECT_EQ(after_write.reads, 4);
  EXPECT_EQ(after_write.written, 4);
  EXPECT_EQ(after_write.shown.back(), std::make_pair(3L, true));
}

TEST(TrialLoop, AWatchedRobotIsObservedOnceAfterEveryRead) {
  CountingRobot robot;
  StepCounter controller;
  StopAfterCycles stop(5);
  std::vector<double> seen_s;
  const long written = run_watched_trial_loop(robot, controller, stop, {[&](const LoopCycle& c) {
                                                ASSERT_NE(c.seen, nullptr);
                                                EXPECT_EQ(c.seen->time_s, c.frame.time_s);
                                                seen_s.push_back(c.seen->time_s);
                                              }});
  EXPECT_EQ(written, 5);
  EXPECT_EQ(robot.observed, 5);
  EXPECT_EQ(seen_s.size(), 5u);
}

}  // namespace
}  // namespace gaitcoach
