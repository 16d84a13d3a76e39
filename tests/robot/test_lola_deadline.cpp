#include <gtest/gtest.h>

#include "robot/lola_deadline.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

TEST(LolaAnswerDeadline, AControllerThatKeepsUpNeverNeedsTheFallback) {
  LolaAnswerDeadline d;
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(d.message_arrived());
    EXPECT_TRUE(d.command_written());
  }
  EXPECT_EQ(d.fallbacks(), 0u);
  EXPECT_EQ(d.unsent_writes(), 0u);
}

TEST(LolaAnswerDeadline, ALateControllerGetsTheFallbackSentForItAndCatchesUp) {
  LolaAnswerDeadline d;
  EXPECT_FALSE(d.message_arrived());  // message 0
  EXPECT_TRUE(d.message_arrived());   // message 1 before any write: answer 0 with the fallback
  EXPECT_TRUE(d.command_written());   // the late write answers message 1
  EXPECT_FALSE(d.command_written());  // a second write for the same cycle is not sent
  EXPECT_FALSE(d.message_arrived());  // message 2: back in step
  EXPECT_TRUE(d.command_written());
  EXPECT_EQ(d.fallbacks(), 1u);
  EXPECT_EQ(d.unsent_writes(), 1u);
}

TEST(LolaAnswerDeadline, AStoppedControllerStillAnswersEveryMessage) {
  LolaAnswerDeadline d;
  d.message_arrived();
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(d.message_arrived());
  EXPECT_EQ(d.fallbacks(), 5u);
  EXPECT_TRUE(d.pending());
}

}  // namespace
}  // namespace gaitcoach
