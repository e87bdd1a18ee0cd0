// The disk floor on a real small file system: a 64 MiB tmpfs as the archive, in a mount
// namespace of the daemons' own (nothing leaks to the host), filled past min-free.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <thread>

#include "core/archive/heartbeat.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/ops/ops_node.h"

namespace divitor::ops::testing {
namespace {

using ingest::testing::SyntheticSeries;

using divitor::testing::eventually;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Mounting needs root; without it the test says so and skips, but under CI it fails.
bool canMountTmpfs() {
  return divitor::testing::run({"unshare", "-m", "--propagation", "private", "sh", "-c",
                                "d=$(mktemp -d) && mount -t tmpfs -o size=1m tmpfs \"$d\" && umount \"$d\"; r=$?; rmdir \"$d\"; exit $r"})
             .exitCode == 0;
}

void fill(const std::filesystem::path& file, off_t bytes) {
  const int fd = ::open(file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  ASSERT_GE(fd, 0) << file;
  EXPECT_EQ(::posix_fallocate(fd, 0, bytes), 0) << file;
  ::close(fd);
}

TEST(DiskFloor, BelowMinFreeStoresAreRefusedEchoAndQueriesGoOnAndItResumes) {
  if (!canMountTmpfs()) {
    if (divitor::testing::inCi()) FAIL() << "cannot mount a tmpfs in a mount namespace (root needed) under CI";
    GTEST_SKIP() << "cannot mount a tmpfs in a mount namespace (not root?): the disk-floor test is not run";
  }
  Node node({"min-free=\"24MiB\"", "", "64m"});
  node.startScp();
  const std::string lab = node.addKey("lab", true);
  const std::filesystem::path archive = node.archiveSeen();
  ASSERT_TRUE(std::filesystem::exists(archive / "index.sqlite")) << archive;
  // (divitor clinic add ran inside the namespace: the host folder stays empty.)
  ASSERT_FALSE(std::filesystem::exists(node.archive() / "index.sqlite")) << "the tmpfs is visible outside its namespace";

  SyntheticSeries s;
  s.studyUid = "1.2.826.0.1.3680043.10.23.100";
  s.seriesUid = s.studyUid + ".1";
  s.slices = 4;
  s.blocks = {{1, 3}};
  const auto files = ingest::testing::writeSyntheticSeries(s, node.dir() / "send");
  const auto first = node.storescu({files[0]});
  ASSERT_EQ(storeStatuses(first), std::vector<std::string>{"Success"}) << first.out << first.err << node.logs();

  // Fill the tmpfs to 48 MiB of 64: 16 MiB free, below the 24 MiB floor.
  fill(archive / "filler", 48 << 20);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // the floor is re-read once a second
  const auto refused = node.storescu({files[1], files[2]});
  const auto statuses = storeStatuses(refused);
  ASSERT_EQ(statuses.size(), 2u) << refused.out << refused.err;
  for (const auto& st : statuses) EXPECT_NE(st.find("Refused: OutOfResources"), std::string::npos) << st;
  const auto refusedAgain = node.storescu({files[1]});
  EXPECT_NE(storeStatuses(refusedAgain).at(0).find("OutOfResources"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(archive / "dicom" / s.studyUid / s.seriesUid / (s.sopUid(1) + ".dcm")));
  EXPECT_EQ(node.echoscu().exitCode, 0) << "C-ECHO must go on below the floor";
  EXPECT_EQ(node.get("/metrics", lab).status, 200) << "queries must go on below the floor";
  const Node::Http health = node.get("/health");
  EXPECT_EQ(health.status, 503);
  EXPECT_NE(health.body.find("check free-space: "), std::string::npos);
  EXPECT_NE(health.body.find("below min-free 25165824"), std::string::npos) << health.body;
  const Node::Http metrics = node.get("/metrics", lab);
  EXPECT_EQ(sample(metrics.body, "divitor_disk_below_floor"), 1) << metrics.body;
  EXPECT_EQ(sample(metrics.body, "divitor_store_failures_total{status=\"A700\"}"), 3) << metrics.body;

  // renderd, in the same namespace, starts no job below the floor and says so in its heartbeat.
  // The job comes from a malformed spool file: once started, it fails, which shows that it
  // started. (The index is read with renderd --list inside the namespace: SQLite resolves
  // /proc/PID/root to the host's own root.)
  std::filesystem::create_directories(archive / "spool" / "pending");
  divitor::testing::writeFile(archive / "spool" / "pending" / "E23.render.xml", "<render-batch/>");
  const auto listJobs = [&] {
    return divitor::testing::run(
               node.inNamespace({divitor::testing::binaryPath("divitor-renderd").string(), "--config",
                                 node.config().string(), "--list"}))
        .out;
  };
  const std::regex pendingNeverStarted("\\n1 +E23 +pending +0 ");
  node.startRenderd();
  ASSERT_TRUE(eventually(
      [&] {
        try {
          const auto beats = archive::readHeartbeats(archive);
          return beats.size() == 1 && beats[0].beat && beats[0].beat->belowFloor;
        } catch (const std::exception&) {
          return false;
        }
      },
      std::chrono::seconds(20)))
      << node.logs();
  EXPECT_NE(node.get("/health").body.find("check renderd: not starting jobs"), std::string::npos);
  ASSERT_TRUE(eventually([&] { return std::regex_search(listJobs(), pendingNeverStarted); }, std::chrono::seconds(15)))
      << listJobs() << node.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // two more turns of renderd's loop
  EXPECT_TRUE(std::regex_search(listJobs(), pendingNeverStarted)) << "a job started below the floor:\n" << listJobs();

  // Space back: both resume by themselves.
  std::filesystem::remove(archive / "filler");
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const auto resumed = node.storescu({files[1], files[2], files[3]});
  EXPECT_EQ(storeStatuses(resumed), (std::vector<std::string>{"Success", "Success", "Success"}))
      << resumed.out << resumed.err << node.logs();
  EXPECT_TRUE(eventually(
      [&] {
        try {
          const auto beats = archive::readHeartbeats(archive);
          return beats.size() == 1 && beats[0].beat && !beats[0].beat->belowFloor;
        } catch (const std::exception&) {
          return false;
        }
      },
      std::chrono::seconds(20)));
  EXPECT_TRUE(eventually([&] { return std::regex_search(listJobs(), std::regex("\\n1 +E23 +[a-z]+ +[1-9]")); },
                         std::chrono::seconds(20)))
      << "renderd did not resume above the floor\n"
      << listJobs() << node.logs();
  EXPECT_EQ(node.stopRenderd(), 0);
  EXPECT_EQ(node.stopScp(), 0) << node.logs();
  // The reason was logged once per crossing, not once per refused C-STORE.
  const std::string scpLog = node.log("divitor-scp.log");
  EXPECT_EQ(count(scpLog, "below the floor of 25165824 (min-free)"), 1u) << scpLog;
  EXPECT_EQ(count(scpLog, "above the floor again: storing"), 1u) << scpLog;
  const std::string renderdLog = node.log("divitor-renderd.log");
  EXPECT_EQ(count(renderdLog, "no job starts until space is back"), 1u) << renderdLog;
  EXPECT_EQ(count(renderdLog, "above the floor again: jobs start"), 1u) << renderdLog;
}

}  // namespace
}  // namespace divitor::ops::testing
