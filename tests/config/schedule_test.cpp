#include "core/config/schedule.h"

#include <gtest/gtest.h>

#include "core/config/duration.h"

namespace divitor::config {
namespace {

TEST(Schedule, AlwaysAllowsEveryMinute) {
  const auto s = parseSchedule("always");
  ASSERT_TRUE(s);
  for (int m = 0; m < 1440; m += 7) EXPECT_TRUE(s->allows(m));
  EXPECT_EQ(s->minutesUntilOpen(100), 0);
}

TEST(Schedule, WindowAcrossMidnight) {
  const auto s = parseSchedule("22:00-06:00");
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->allows(22 * 60));
  EXPECT_TRUE(s->allows(23 * 60 + 59));
  EXPECT_TRUE(s->allows(0));
  EXPECT_TRUE(s->allows(5 * 60 + 59));
  EXPECT_FALSE(s->allows(6 * 60));  // the end is excluded
  EXPECT_FALSE(s->allows(12 * 60));
  EXPECT_FALSE(s->allows(21 * 60 + 59));
  EXPECT_EQ(s->minutesUntilOpen(21 * 60), 60);
  EXPECT_EQ(s->minutesUntilOpen(6 * 60), 16 * 60);
}

TEST(Schedule, SeveralWindows) {
  const auto s = parseSchedule("01:00-02:00, 12:30-13:00");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->windows.size(), 2u);
  EXPECT_TRUE(s->allows(60));
  EXPECT_FALSE(s->allows(120));
  EXPECT_TRUE(s->allows(12 * 60 + 45));
  EXPECT_EQ(s->minutesUntilOpen(2 * 60), 10 * 60 + 30);
  EXPECT_EQ(s->toString(), "01:00-02:00,12:30-13:00");
  EXPECT_EQ(parseSchedule(s->toString()), s);
}

TEST(Schedule, Malformed) {
  for (const char* bad : {"", "never", "22:00", "22-06", "2:00-06:00", "22:00-06:60", "24:00-01:00", "22:00-06:00,",
                          ",22:00-06:00", "05:00-05:00", "aa:bb-cc:dd", "22:00--06:00", "22:00-06:00x"})
    EXPECT_FALSE(parseSchedule(bad)) << bad;
}

TEST(Duration, Units) {
  using std::chrono::milliseconds;
  EXPECT_EQ(parseDuration("30"), milliseconds(30000));
  EXPECT_EQ(parseDuration("30s"), milliseconds(30000));
  EXPECT_EQ(parseDuration("500ms"), milliseconds(500));
  EXPECT_EQ(parseDuration("90m"), milliseconds(90 * 60000));
  EXPECT_EQ(parseDuration("1h"), milliseconds(3600000));
  EXPECT_EQ(parseDuration("2d"), milliseconds(2 * 86400000LL));
  EXPECT_EQ(parseDuration("0"), milliseconds(0));
  for (const char* bad : {"", "s", "-1s", "1.5h", "1 h", "1H", "1w", "99999999999999999999", "9999999999999999d", "+5s"})
    EXPECT_FALSE(parseDuration(bad)) << bad;
}

TEST(ByteSize, Units) {
  EXPECT_EQ(parseByteSize("65536"), 65536u);
  EXPECT_EQ(parseByteSize("64KiB"), 65536u);
  EXPECT_EQ(parseByteSize("4GiB"), 4ull << 30);
  EXPECT_EQ(parseByteSize("1MB"), 1000000u);
  for (const char* bad : {"", "MiB", "-1", "1.5GiB", "4 GiB", "4gib", "99999999999TiB"})
    EXPECT_FALSE(parseByteSize(bad)) << bad;
}

}  // namespace
}  // namespace divitor::config
