#include "teacher_bot/wiimote.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

// The paper's mapping, axis by axis: Nunchuk yaw → left X, Nunchuk pitch → left Y, Wiimote yaw
// → right X, Wiimote pitch → right Y, each γ × (angle − neutral).
TEST(WiimoteMapping, EachHandleAxisMovesItsOwnFootAxisByGammaTimesRadians) {
  const HandleAngles neutral{0.1, -0.2, 0.05, 0.3};
  const WiimoteMapping mapping(kPaperGamma_mm_per_rad, neutral);
  const double turn_rad = 0.3;
  for (std::size_t axis = 0; axis < 4; ++axis) {
    auto a = neutral.as_array();
    a[axis] += turn_rad;
    const auto mm = mapping.correction(HandleAngles::from_array(a)).as_array();
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_NEAR(mm[k], k == axis ? 50.0 * turn_rad : 0.0, 1e-12)
          << "axis " << axis << " foot " << k;
    }
  }
  HandleAngles tilted = neutral;
  tilted.nunchuk_yaw_rad += 0.2;
  EXPECT_NEAR(mapping.correction(tilted).left_x_mm, 10.0, 1e-12);
  tilted = neutral;
  tilted.nunchuk_pitch_rad -= 0.2;
  EXPECT_NEAR(mapping.correction(tilted).left_y_mm, -10.0, 1e-12);
  tilted = neutral;
  tilted.wiimote_yaw_rad += 0.4;
  EXPECT_NEAR(mapping.correction(tilted).right_x_mm, 20.0, 1e-12);
  tilted = neutral;
  tilted.wiimote_pitch_rad += 0.1;
  EXPECT_NEAR(mapping.correction(tilted).right_y_mm, 5.0, 1e-12);
}

TEST(WiimoteMapping, NeutralIsNoCorrectionAndGammaIsConfigurable) {
  const HandleAngles neutral{0.1, -0.2, 0.05, 0.3};
  EXPECT_TRUE(WiimoteMapping(50.0, neutral).correction(neutral).is_zero());
  HandleAngles a{};
  a.wiimote_pitch_rad = 0.5;
  EXPECT_NEAR(WiimoteMapping(20.0).correction(a).right_y_mm, 10.0, 1e-12);
}

TEST(WiimoteMapping, AnglesForIsTheInverse) {
  const WiimoteMapping mapping(50.0, {0.1, -0.2, 0.05, 0.3});
  const FootCorrection c{12.0, -7.5, 3.0, 25.0};
  const auto back = mapping.correction(mapping.angles_for(c)).as_array();
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(back[k], c.as_array()[k], 1e-12);
}

TEST(WiimoteMapping, RefusesABadGamma) {
  EXPECT_THROW(WiimoteMapping(0.0), InputError);
  EXPECT_THROW(WiimoteMapping(-50.0), InputError);
  EXPECT_THROW(WiimoteMapping(std::numeric_limits<double>::quiet_NaN()), InputError);
}

HandOptions steady_hands() {
  HandOptions h;
  h.noise_rad = 0.0;
  h.max_rate_radps = 1000.0;
  return h;
}

// Drives the hands with `desired(t)` from 0 to end_s and returns what they held at each step.
template <typename F>
std::vector<std::pair<double, HandleAngles>> drive(HandModel& hands, F desired, double end_s) {
  std::vector<std::pair<double, HandleAngles>> out;
  for (int k = 0; k * testing::kCycle_s <= end_s + 1e-9; ++k) {
    const double t = k * testing::kCycle_s;
    out.push_back({t, hands.move(desired(t), t)});
  }
  return out;
}

HandleAngles pitch_only(double a) {
  HandleAngles h{};
  h.wiimote_pitch_rad = a;
  return h;
}

TEST(HandModel, AStepInTheDesiredAngleAppearsAfterTheReactionDelay) {
  for (double delay_s : {0.2, 0.25, 0.3}) {
    HandOptions options = steady_hands();
    options.reaction_delay_s = delay_s;
    HandModel hands(options, {}, 7);
    const auto held = drive(
        hands, [](double t) { return pitch_only(t >= 1.0 - 1e-9 ? 0.3 : 0.0); }, 2.0);
    for (const auto& [t, a] : held) {
      if (t < 1.0 + delay_s - 1e-6) {
        EXPECT_EQ(a.wiimote_pitch_rad, 0.0) << "delay " << delay_s << " at t = " << t;
      } else {
        EXPECT_NEAR(a.wiimote_pitch_rad, 0.3, 1e-12) << "delay " << delay_s << " at t = " << t;
      }
      EXPECT_EQ(a.nunchuk_yaw_rad, 0.0);
    }
  }
}

TEST(HandModel, HandlesStayWithinTheirRangeOfNeutral) {
  HandOptions options = steady_hands();
  options.range_rad = 0.6;
  const HandleAngles neutral{0.0, 0.1, 0.0, -0.1};
  HandModel hands(options, neutral, 7);
  const auto up = drive(
      hands,
      [](double) {
        return HandleAngles{2, 2, -2, 2};
      },
      1.0);
  const HandleAngles last = up.back().second;
  EXPECT_NEAR(last.nunchuk_yaw_rad, 0.6, 1e-12);
  EXPECT_NEAR(last.nunchuk_pitch_rad, 0.7, 1e-12);
  EXPECT_NEAR(last.wiimote_yaw_rad, -0.6, 1e-12);
  EXPECT_NEAR(last.wiimote_pitch_rad, 0.5, 1e-12);
  for (const auto& [t, a] : up) {
    const auto v = a.as_array(), n = neutral.as_array();
    for (std::size_t k = 0; k < 4; ++k) EXPECT_LE(std::abs(v[k] - n[k]), 0.6 + 1e-12);
  }
}

TEST(HandModel, HandlesTurnNoFasterThanTheWristCan) {
  HandOptions options = steady_hands();
  options.reaction_delay_s = 0.0;
  options.max_rate_radps = 1.0;
  HandModel hands(options, {}, 7);
  const auto held = drive(
      hands, [](double t) { return pitch_only(t > 0 ? 0.5 : 0.0); }, 1.0);
  for (std::size_t k = 1; k < held.size(); ++k) {
    EXPECT_LE(held[k].second.wiimote_pitch_rad - held[k - 1].second.wiimote_pitch_rad,
              1.0 * testing::kCycle_s + 1e-12);
  }
  // 0.5 rad at 1 rad/s: there after 0.5 s, not before.
  for (const auto& [t, a] : held) {
    if (t < 0.5 - 1e-6) {
      EXPECT_LT(a.wiimote_pitch_rad, 0.5 - 1e-9) << t;
    }
    if (t > 0.52) {
      EXPECT_NEAR(a.wiimote_pitch_rad, 0.5, 1e-12) << t;
    }
  }
}

TEST(HandModel, ImpreciseHandsAreSeededAndAboutAsImpreciseAsConfigured) {
  HandOptions options;
  options.noise_rad = 0.02;
  auto record = [&](std::uint64_t seed) {
    HandModel hands(options, {}, seed);
    std::vector<double> v;
    for (const auto& [t, a] : drive(
             hands, [](double) { return pitch_only(0.2); }, 200.0)) {
      if (t > 1.0) v.push_back(a.wiimote_pitch_rad);
    }
    return v;
  };
  const auto a = record(3), b = record(3), c = record(4);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double sum = 0, sum_sq = 0;
  for (double x : a) {
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / a.size();
  const double sd = std::sqrt(sum_sq / a.size() - mean * mean);
  EXPECT_NEAR(mean, 0.2, 0.01);
  EXPECT_GT(sd, 0.5 * options.noise_rad);
  EXPECT_LT(sd, 1.5 * options.noise_rad);

  HandModel hands(options, {}, 3);
  drive(
      hands, [](double) { return pitch_only(0.4); }, 3.0);
  hands.reset(3);
  EXPECT_EQ(hands.held().wiimote_pitch_rad, 0.0);
}

TEST(HandModel, RefusesTimeGoingBackAndBadOptions) {
  HandModel hands(HandOptions{}, {}, 1);
  hands.move({}, 1.0);
  EXPECT_THROW(hands.move({}, 0.5), InputError);
  HandOptions bad;
  bad.reaction_delay_s = -0.1;
  EXPECT_THROW(HandModel(bad, {}, 1), InputError);
  bad = {};
  bad.range_rad = 0.0;
  EXPECT_THROW(HandModel(bad, {}, 1), InputError);
  bad = {};
  bad.max_rate_radps = std::numeric_limits<double>::infinity();
  EXPECT_THROW(HandModel(bad, {}, 1), InputError);
}

}  // namespace
}  // namespace gaitcoach
