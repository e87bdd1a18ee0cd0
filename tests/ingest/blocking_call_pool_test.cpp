#include "core/ingest/blocking_call_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <vector>

#include "core/error/error.h"

namespace divitor::ingest {

using namespace std::chrono_literals;

TEST(BlockingCallPool, CallsRunBesideEachOtherNotQueuedBehindOneAnother) {
  BlockingCallPool pool;
  std::atomic<int> inside{0}, most{0};
  {
    std::vector<PendingCall> calls;
    for (int i = 0; i < 4; ++i) {
      calls.push_back(pool.run([&] {
        const int now = ++inside;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        std::this_thread::sleep_for(200ms);  // a disk wait
        --inside;
      }));
    }
    for (PendingCall& c : calls) c.get();
  }
  EXPECT_EQ(most.load(), 4) << "the four waits overlapped";
}

TEST(BlockingCallPool, GetRethrowsTheCallsError) {
  BlockingCallPool pool;
  PendingCall failing = pool.run([] { throwIo("/archive/x.dcm", "fsync failed"); });
  EXPECT_THROW(failing.get(), Error);
  PendingCall fine = pool.run([] {});
  EXPECT_NO_THROW(fine.get());
}

TEST(BlockingCallPool, APendingCallLeftUntakenIsWaitedForAtDestruction) {
  BlockingCallPool pool;
  std::atomic<bool> finished{false};
  {
    PendingCall call = pool.run([&] {
      std::this_thread::sleep_for(100ms);
      finished = true;
    });
  }  // the caller leaves early (an error path): the call still ends before its data goes
  EXPECT_TRUE(finished.load());
}

}  // namespace divitor::ingest
