#include "core/ingest/directory_group_sync.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

TEST(DirectoryGroupSync, ConcurrentCallersAllReturnAndTheFolderCanBeSyncedAgain) {
  divitor::testing::TempDir tmp{"divitor-dirsync"};
  DirectoryGroupSync sync;
  std::atomic<int> returned{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 20; ++i) {
        sync.sync(tmp.path());
        ++returned;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(returned.load(), 160);
  EXPECT_NO_THROW(sync.sync(tmp.path()));  // a fresh entry after the others were dropped
}

TEST(DirectoryGroupSync, AFolderThatCannotBeSyncedIsAnIoErrorNamingIt) {
  divitor::testing::TempDir tmp{"divitor-dirsync"};
  DirectoryGroupSync sync;
  const fs::path missing = tmp.path() / "gone";
  try {
    sync.sync(missing);
    FAIL() << "no error for a missing folder";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  fs::create_directories(missing);
  EXPECT_NO_THROW(sync.sync(missing)) << "a later call syncs again instead of reusing the failure";
}

}  // namespace divitor::ingest
