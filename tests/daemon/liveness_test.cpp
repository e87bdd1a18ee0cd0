// The loops a daemon's watchdog vouches for: stuck once a loop has not beaten within its
// allowance, alive again at its next beat.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/error/error.h"
#include "daemon/liveness.h"

namespace divitor::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = Liveness::Clock;

TEST(Liveness, ALoopIsStuckOnlyAfterItsAllowanceWithoutABeat) {
  Liveness liveness;
  const Clock::time_point t0{std::chrono::seconds(1000)};
  Liveness::Loop& listener = liveness.add("dicom-listener", 2s, t0);
  Liveness::Loop& tracker = liveness.add("series-tracker", 60s, t0);
  EXPECT_TRUE(liveness.stalled(t0).empty());
  EXPECT_TRUE(liveness.stalled(t0 + 2s).empty()) << "exactly the allowance is not yet stuck";

  const auto late = liveness.stalled(t0 + 2s + 1ms);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].loop, "dicom-listener");
  EXPECT_EQ(late[0].age, 2001ms);

  listener.beat(t0 + 3s);
  EXPECT_TRUE(liveness.stalled(t0 + 4s).empty());
  const auto both = liveness.stalled(t0 + 61s);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].loop, "dicom-listener") << "in the order added";
  EXPECT_EQ(both[1].loop, "series-tracker");
  EXPECT_EQ(describeStalls(both), "dicom-listener for 58 s, series-tracker for 61 s");
  tracker.beat(t0 + 61s);
  EXPECT_EQ(liveness.stalled(t0 + 61s).size(), 1u);
}

TEST(Liveness, BeatsFromOtherThreadsAreSeen) {
  Liveness liveness;
  Liveness::Loop& loop = liveness.add("query-endpoint", 50ms);
  std::atomic<bool> stop{false};
  std::thread beater([&] {
    while (!stop) {
      loop.beat();
      std::this_thread::sleep_for(1ms);
    }
  });
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(liveness.stalled().empty());
  stop = true;
  beater.join();
  std::this_thread::sleep_for(120ms);
  EXPECT_EQ(liveness.stalled().size(), 1u);
}

TEST(Liveness, AnAllowanceMustBePositive) {
  Liveness liveness;
  EXPECT_THROW(liveness.add("x", 0ms), Error);
}

}  // namespace
}  // namespace divitor::daemon
