#include "teacher_bot/hand_events.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "robot/error.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_hand_events(text, "hands.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(HandEvents, FormattedEventsReadBackExactly) {
  std::vector<HandEvent> events;
  events.push_back({0.0, Handle::kWiimote, {0.01, -0.02, 1.0}, 0});
  events.push_back(
      {0.0123456789, Handle::kNunchuk, {0.1, 0.7071067811865476, 0.7}, hand_button::kZ});
  events.push_back({1.5,
                    Handle::kWiimote,
                    {-0.3, 0.0, 0.95},
                    hand_button::kB | hand_button::kA | hand_button::kPlus | hand_button::kHome});
  std::string text = std::string(kHandEventsHeader) + "\n# a comment\n\n";
  for (const auto& e : events) text += format_hand_event(e) + "   # trailing comment\n";
  const auto back = parse_hand_events(text, "x");
  ASSERT_EQ(back.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(back[i].time_s, events[i].time_s);
    EXPECT_EQ(back[i].handle, events[i].handle);
    EXPECT_EQ(back[i].accel_g, events[i].accel_g);
    EXPECT_EQ(back[i].buttons, events[i].buttons);
  }
  EXPECT_EQ(format_hand_event(events[2]), "1.5 wiimote -0.3 0 0.95 A+B+plus+home");
  EXPECT_EQ(buttons_text(0), "-");
}

TEST(HandEvents, BadInputNamesTheFileLineAndField) {
  const std::string h = std::string(kHandEventsHeader) + "\n";
  EXPECT_EQ(error_of("0 wiimote 0 0 1 -\n"),
            "hands.txt:1: expected the header line 'gaitcoach-hands 1', got '0 wiimote 0 0 1 -'");
  EXPECT_EQ(error_of("gaitcoach-hands 2\n"),
            "hands.txt:1: hand-event format version 2 is not known (this build reads version 1)");
  EXPECT_EQ(error_of(""), "hands.txt: empty; expected the header line 'gaitcoach-hands 1'");
  EXPECT_EQ(error_of(h + "0 wiimote 0 0 1\n"),
            "hands.txt:2: expected 6 fields (time_s handle ax_g ay_g az_g buttons), got 5");
  EXPECT_EQ(error_of(h + "0 wiimote 0 abc 1 -\n"),
            "hands.txt:2: field ay_g: expected a finite number, got 'abc'");
  EXPECT_EQ(error_of(h + "0 wiimote 0 0 nan -\n"),
            "hands.txt:2: field az_g: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of(h + "0 classic 0 0 1 -\n"),
            "hands.txt:2: field handle: expected wiimote or nunchuk, got 'classic'");
  EXPECT_NE(
      error_of(h + "0 wiimote 0 0 1 B+X\n").find("hands.txt:2: field buttons: unknown button 'X'"),
      std::string::npos);
  EXPECT_EQ(error_of(h + "-1 wiimote 0 0 1 -\n"),
            "hands.txt:2: field time_s: expected a time >= 0, got -1");
  EXPECT_EQ(error_of(h + "# c\n2 wiimote 0 0 1 -\n1 nunchuk 0 0 1 -\n"),
            "hands.txt:4: field time_s: 1 s comes before the line above's 2 s (times must not "
            "decrease)");
}

TEST(HandEvents, AMissingFileIsBadInput) {
  EXPECT_THROW(read_hand_events(testing::temp_dir("hands-missing") / "none.txt"), InputError);
}

TEST(ReplayHandSource, GivesEachEventOnceWhenItsTimeHasCome) {
  const auto dir = testing::temp_dir("hands-replay");
  {
    std::ofstream out(dir / "h.txt");
    out << kHandEventsHeader << "\n0.1 wiimote 0 0 1 -\n0.2 nunchuk 0 0 1 C\n0.2 wiimote 0 0 1 B\n";
  }
  ReplayHandSource replay(dir / "h.txt");
  EXPECT_EQ(replay.kind(), "replay");
  EXPECT_EQ(replay.describe(), (dir / "h.txt").string());
  EXPECT_TRUE(replay.poll(0.05).empty());
  EXPECT_EQ(replay.poll(0.1).size(), 1u);
  EXPECT_TRUE(replay.poll(0.15).empty());
  EXPECT_FALSE(replay.finished());
  const auto two = replay.poll(5.0);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].handle, Handle::kNunchuk);
  EXPECT_EQ(two[1].buttons, hand_button::kB);
  EXPECT_TRUE(replay.finished());
  EXPECT_TRUE(replay.poll(6.0).empty());
}

}  // namespace
}  // namespace gaitcoach
