// renderd's heartbeat file: what the SCP reads for /health and /metrics, one file per
// render host; written and read back unchanged, malformed files named with their line.
#include <gtest/gtest.h>

#include "core/archive/heartbeat.h"
#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::archive {
namespace {

using divitor::testing::TempDir;
using divitor::testing::writeFile;

TEST(Heartbeat, StageDurationsFallInTheirBucketsAndRoundTrip) {
  TempDir dir;
  Heartbeat beat{"render-a:12", 1700000000123, true, 3, 9, 1700000100000, false, {}};
  beat.stages["maxillary/surface"].observe(0.1);   // on a bound: that bucket (le)
  beat.stages["maxillary/surface"].observe(4.0);
  beat.stages["maxillary/surface"].observe(7200);  // above every bound
  beat.stages["manifest"].observe(0.01);
  const StageDurations& s = beat.stages["maxillary/surface"];
  EXPECT_EQ(s.count(), 3u);
  EXPECT_EQ(s.buckets.front(), 1u);
  EXPECT_EQ(s.buckets[5], 1u) << "4 s in le=5";
  EXPECT_EQ(s.buckets.back(), 1u);
  EXPECT_DOUBLE_EQ(s.sum, 7204.1);

  const auto file = heartbeatPath(dir.path(), ownerHost(beat.owner));
  EXPECT_EQ(file, dir.path() / "heartbeats" / "render-a.heartbeat");
  writeHeartbeat(file, beat);
  const auto back = readHeartbeat(file);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, beat);
}

TEST(Heartbeat, EveryHostHasItsOwnFileAndAnUnreadableOneIsNamed) {
  TempDir dir;
  EXPECT_TRUE(readHeartbeats(dir.path()).empty()) << "no folder yet: no host";
  writeHeartbeat(heartbeatPath(dir.path(), "a"), Heartbeat{"a:1", 10, false, 0, 0, std::nullopt, false, {}});
  writeHeartbeat(heartbeatPath(dir.path(), "b/../../etc"), Heartbeat{"b:2", 20, false, 0, 0, std::nullopt, true, {}});
  writeFile(heartbeatDir(dir.path()) / "c.heartbeat", "at=1\nstage.manifest=1,2;0.5\n");
  writeFile(heartbeatDir(dir.path()) / "notes.txt", "not a heartbeat");
  const auto files = readHeartbeats(dir.path());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].beat->owner, "a:1");
  EXPECT_EQ(files[1].file.filename(), "b_.._.._etc.heartbeat") << "a host name cannot leave the folder";
  EXPECT_TRUE(files[1].beat->belowFloor);
  EXPECT_FALSE(files[2].beat);
  EXPECT_NE(files[2].error.find("c.heartbeat:2"), std::string::npos) << files[2].error;
  EXPECT_NE(files[2].error.find("bucket counts"), std::string::npos) << files[2].error;
}

TEST(Heartbeat, MalformedStageLinesAreRefusedWithTheirLine) {
  TempDir dir;
  const auto file = dir.path() / "x.heartbeat";
  const std::string buckets = "0,0,0,0,0,0,0,0,0,0,0,0,0,0,1";  // 15 = 14 bounds + above
  for (const std::string& bad : std::vector<std::string>{"stage.Upper=" + buckets + ";1", "stage.=" + buckets + ";1", "stage.a=" + buckets,
                                 "stage.a=" + buckets + ";-1", "stage.a=" + buckets + ";x", "stage.a=" + buckets + ",1;1",
                                 std::string("stage.a=0,0;1"), "stage.a=" + buckets + ";nan"}) {
    writeFile(file, "at=1\n" + bad + "\n");
    try {
      readHeartbeat(file);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find("x.heartbeat:2"), std::string::npos) << bad << ": " << e.what();
    }
  }
  writeFile(file, "at=1\nstage.a=" + buckets + ";12.5\n");
  EXPECT_EQ(readHeartbeat(file)->stages.at("a").count(), 1u);
}

}  // namespace
}  // namespace divitor::archive
