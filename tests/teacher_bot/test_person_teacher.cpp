#include "teacher_bot/person_teacher.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot/error.hpp"
#include "teacher_bot/wiimote_device.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// A handle lying on its back turned by roll (its right side down) then pitch (its front end
// down), in the handle's frame: what its accelerometer reads at rest.
Eigen::Vector3d reading(double roll_rad, double pitch_rad) {
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  // "Up" seen from the turned handle.
  return turn.transpose() * Eigen::Vector3d::UnitZ();
}

TEST(HandleTilt, RollRightAndTiltForwardArePositive) {
  const Eigen::Vector3d flat(0, 0, 1);
  const auto roll = tilt_from_neutral(flat, reading(0.3, 0.0));
  ASSERT_TRUE(roll);
  EXPECT_NEAR(roll->roll_rad, 0.3, 1e-12);
  EXPECT_NEAR(roll->pitch_rad, 0.0, 1e-12);
  // Rolled right, the handle's right side (+x) is lower: "up" has a part against +x.
  EXPECT_LT(reading(0.3, 0.0).x(), 0.0);
  const auto pitch = tilt_from_neutral(flat, reading(0.0, 0.2));
  ASSERT_TRUE(pitch);
  EXPECT_NEAR(pitch->pitch_rad, 0.2, 1e-12);
  EXPECT_NEAR(pitch->roll_rad, 0.0, 1e-12);
  // The gravity's length does not matter (uncalibrated counts).
  EXPECT_NEAR(tilt_from_neutral(2.0 * flat, 0.5 * reading(0, 0.2))->pitch_rad, 0.2, 1e-12);
}

TEST(HandleTilt, AHandleHeldUprightTiltsAsThePersonSeesIt) {
  // A Nunchuk held upright, its front end up: in the neutral pose "up" is along its y axis.
  const Eigen::Vector3d upright(0, 1, 0);
  // Tilted forward by 0.2 (the top away from the person): up moves toward its face (z).
  const Eigen::Vector3d forward(0, std::cos(0.2), std::sin(0.2));
  EXPECT_NEAR(tilt_from_neutral(upright, forward)->pitch_rad, 0.2, 1e-12);
  EXPECT_NEAR(tilt_from_neutral(upright, forward)->roll_rad, 0.0, 1e-12);
  // Held with its x axis vertical there is no roll to speak of.
  EXPECT_FALSE(tilt_from_neutral(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(tilt_from_neutral(Eigen::Vector3d::Zero(), upright));
}

TEST(HandsMapping, FeetFollowFig8AndHipsBendTowardTheTurn) {
  HandsTilt t;
  t.wiimote = {0.1, 0.0};  // Wiimote rolled right
  t.nunchuk = {0.0, 0.2};  // Nunchuk tilted forward
  const FootCorrection feet =
      WiimoteMapping(kPaperGamma_mm_per_rad).correction(foot_handle_angles(t));
  EXPECT_NEAR(feet.right_y_mm, -5.0, 1e-12);  // the right foot goes right
  EXPECT_NEAR(feet.right_x_mm, 0.0, 1e-12);
  EXPECT_NEAR(feet.left_x_mm, 10.0, 1e-12);  // the left foot goes forward
  EXPECT_NEAR(feet.left_y_mm, 0.0, 1e-12);
  const HipCorrection hips = hip_correction(t, 0.5);
  EXPECT_NEAR(hips.right_roll_rad, -0.05, 1e-12);  // bending right: a negative hip roll
  EXPECT_NEAR(hips.left_pitch_rad, -0.1, 1e-12);   // bending forward: a negative hip pitch
  EXPECT_EQ(hips.left_roll_rad, 0.0);
  EXPECT_EQ(hips.right_pitch_rad, 0.0);
}

// A stream built by hand: both handles every 10 ms, the Wiimote's buttons as given.
class Stream {
 public:
  void at(double t, double w_roll, double w_pitch, std::uint32_t buttons, double n_pitch = 0.0) {
    const auto w = reading(w_roll, w_pitch);
    const auto n = reading(0.0, n_pitch);
    events_.push_back({t, Handle::kWiimote, {w.x(), w.y(), w.z()}, buttons});
    events_.push_back({t, Handle::kNunchuk, {n.x(), n.y(), n.z()}, 0});
  }
  // Holds a pose from t0 to t1.
  void hold(double t0, double t1, double w_roll, double w_pitch, std::uint32_t buttons,
            double n_pitch = 0.0) {
    for (double t = t0; t < t1 - 1e-9; t += 0.01) at(t, w_roll, w_pitch, buttons, n_pitch);
  }
  ReplayHandSource source() const { return ReplayHandSource(events_, "test"); }

 private:
  std::vector<HandEvent> events_;
};

TEST(PersonHands, CorrectsOnlyWhileBIsHeldAndReturnsToZeroAtTheRateLimit) {
  namespace b = hand_button;
  Stream s;
  s.hold(0.0, 0.5, 0.0, 0.0, 0);      // neutral, level
  s.at(0.5, 0.0, 0.0, b::kOne);       // 1: neutral taken
  s.hold(0.51, 1.0, 0.3, 0.0, 0);     // rolled right, B up: nothing applied
  s.hold(1.0, 3.0, 0.3, 0.0, b::kB);  // B held: the roll comes in
  s.hold(3.0, 4.0, 0.3, 0.0, 0);      // B let go: back to zero at the rate limit
  ReplayHandSource source = s.source();
  PersonOptions o;
  o.filter_s = 0.0;
  o.max_rate_radps = 1.0;
  PersonHands hands(source, o);
  double roll_at_1 = 1, roll_at_3 = 0, roll_at_3_1 = 0, roll_at_4 = 1;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    hands.update(t);
    if (k == 99) roll_at_1 = hands.applied().wiimote.roll_rad;
    if (k == 299) roll_at_3 = hands.applied().wiimote.roll_rad;
    if (k == 310) roll_at_3_1 = hands.applied().wiimote.roll_rad;
    if (k == 400) roll_at_4 = hands.applied().wiimote.roll_rad;
    if (k == 40) {
      EXPECT_FALSE(hands.neutral_known());
    }
    if (k == 60) {
      EXPECT_TRUE(hands.neutral_known());
      EXPECT_FALSE(hands.correcting());
    }
    if (k == 150) {
      EXPECT_TRUE(hands.correcting());
      EXPECT_NEAR(hands.held().wiimote.roll_rad, 0.3, 1e-9);
    }
    // B from 1.0 s on, at 1 rad/s: 0.01 rad in its first cycle, 0.1 more by 1.1 s.
    if (k == 110) {
      EXPECT_NEAR(hands.applied().wiimote.roll_rad, 0.11, 1e-9);
    }
  }
  EXPECT_EQ(roll_at_1, 0.0);
  EXPECT_NEAR(roll_at_3, 0.3, 1e-9);
  EXPECT_NEAR(roll_at_3_1, 0.19, 1e-9);
  EXPECT_EQ(roll_at_4, 0.0);
  EXPECT_EQ(hands.applied().wiimote.pitch_rad, 0.0);
}

TEST(PersonHands, ClampsToTheRangeAndAsksForTheEnds) {
  namespace b = hand_button;
  Stream s;
  s.hold(0.0, 0.1, 0.0, 0.0, 0);
  s.at(0.1, 0.0, 0.0, b::kOne);
  s.hold(0.11, 1.0, 0.0, 1.2, b::kB);  // far forward
  s.at(1.0, 0.0, 1.2, b::kB | b::kA);  // A: the run ends
  s.hold(1.01, 1.5, 0.0, 0.0, 0);
  s.at(1.5, 0.0, 0.0, b::kHome);  // Home: the session ends
  s.at(1.6, 0.0, 0.0, 0);
  ReplayHandSource source = s.source();
  PersonOptions o;
  o.filter_s = 0.0;
  o.range_rad = 0.5;
  o.max_rate_radps = 100.0;
  PersonHands hands(source, o);
  for (int k = 0; k <= 90; ++k) hands.update(0.01 * k);
  EXPECT_NEAR(hands.applied().wiimote.pitch_rad, 0.5, 1e-12);
  EXPECT_EQ(hands.request(), TeacherRequest::kNone);
  hands.update(1.0);
  EXPECT_EQ(hands.request(), TeacherRequest::kEndRun);
  hands.update(1.2);
  EXPECT_EQ(hands.request(), TeacherRequest::kNone);  // a press asks once
  hands.update(1.5);
  EXPECT_EQ(hands.request(), TeacherRequest::kEndSession);
  hands.update(1.6);
  EXPECT_EQ(hands.request(), TeacherRequest::kEndRecording);  // the stream is over
}

TEST(PersonTeacher, ContinuesItsClockAcrossRunsAndLogsItsOptions) {
  namespace b = hand_button;
  Stream s;
  s.hold(0.0, 0.1, 0.0, 0.0, 0);
  s.at(0.1, 0.0, 0.0, b::kOne);
  s.hold(0.11, 2.0, 0.0, 0.0, b::kB, 0.2);  // Nunchuk forward with B held
  s.at(2.0, 0.0, 0.0, 0);
  ReplayHandSource source = s.source();
  PersonOptions o;
  o.filter_s = 0.0;
  o.max_rate_radps = 100.0;
  PersonTeacher teacher(source, o);
  EXPECT_EQ(teacher.name(), "replay");
  teacher.reset(1);
  EXPECT_EQ(teacher.correct({}, 0.0).left_x_mm, 0.0);
  teacher.correct({}, 0.5);
  teacher.reset(2);  // a new run: from the session's 0.5 s on, nothing applied yet
  const FootCorrection c = teacher.correct({}, 0.5);  // the session's 1.0 s
  EXPECT_NEAR(c.left_x_mm, 50.0 * 0.2, 1e-9);
  EXPECT_EQ(teacher.request(), TeacherRequest::kNone);
  teacher.correct({}, 1.6);  // the session's 2.1 s: the stream is over
  EXPECT_EQ(teacher.request(), TeacherRequest::kEndRecording);
  const auto params = teacher.parameters();
  ASSERT_EQ(params.size(), 4u);
  EXPECT_EQ(params[3].first, "gamma_mm_per_rad");

  PersonOptions bad;
  bad.max_rate_radps = 0.0;
  EXPECT_THROW(PersonTeacher(source, bad), InputError);
  EXPECT_THROW(set_person_option(bad, "nope", 1.0), InputError);
}

TEST(PersonHipTeacher, BendsTheHipsTowardTheTurn) {
  namespace b = hand_button;
  Stream s;
  s.hold(0.0, 0.1, 0.0, 0.0, 0);
  s.at(0.1, 0.0, 0.0, b::kOne);
  s.hold(0.11, 1.0, 0.25, 0.0, b::kB);
  ReplayHandSource source = s.source();
  PersonOptions o;
  o.filter_s = 0.0;
  o.max_rate_radps = 100.0;
  PersonHipTeacher teacher(source, o);
  teacher.reset(1);
  teacher.correct({}, 0.0);
  const HipCorrection h = teacher.correct({}, 0.9);
  EXPECT_NEAR(h.right_roll_rad, -0.2 * 0.25, 1e-9);
  EXPECT_EQ(h.left_roll_rad, 0.0);
}

// No Wiimote is connected to a test machine: the device path says what it looked for.
TEST(WiimoteHandSource, WithoutAWiimoteSaysWhatWasLookedFor) {
  if (!list_wiimotes().empty()) GTEST_SKIP() << "a Wiimote is connected";
  try {
    WiimoteHandSource source;
    FAIL() << "opened a Wiimote that is not there";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no Wiimote found"), std::string::npos) << what;
    EXPECT_NE(what.find("hid-wiimote"), std::string::npos) << what;
    EXPECT_NE(what.find("/sys/bus/hid/devices"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  try {
    WiimoteHandSource source("/sys/bus/hid/devices/none");
    FAIL() << "opened a Wiimote that is not there";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/sys/bus/hid/devices/none is not a Wiimote"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gaitcoach
