#include "agent/duration_text.h"

#include <gtest/gtest.h>

TEST(DurationText, MinutesThenHours) {
  EXPECT_EQ(agent::duration_text(0), "0m00s");
  EXPECT_EQ(agent::duration_text(185.9), "3m05s");
  EXPECT_EQ(agent::duration_text(3599), "59m59s");
  EXPECT_EQ(agent::duration_text(3600 + 2 * 60 + 59), "1h02m");
  EXPECT_EQ(agent::duration_text(-5), "0m00s");  // an estimate below zero is shown as none
}
