// GET /health and GET /metrics of a running node, scraped while a series arrives.
#include <gtest/gtest.h>

#include <thread>

#include "core/archive/heartbeat.h"
#include "core/archive/records.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/ops/ops_node.h"

namespace divitor::ops::testing {
namespace {

using ingest::testing::SyntheticSeries;

using divitor::testing::eventually;

SyntheticSeries series(int n, int slices) {
  SyntheticSeries s;
  s.studyUid = "1.2.826.0.1.3680043.10.23." + std::to_string(n);
  s.seriesUid = s.studyUid + ".1";
  s.accession = "OPS" + std::to_string(n);
  s.slices = slices;
  s.blocks = {{1, slices - 1}};
  return s;
}

TEST(Observe, HealthNamesWhatIsWrongAndMetricsCountAStoredSeries) {
  Node node;
  node.startScp();
  const std::string lab = node.addKey("lab", true), clinic = node.addKey("north", false);

  // No renderd yet: unhealthy, and the reason says so.
  Node::Http health = node.get("/health");
  EXPECT_EQ(health.status, 503) << health.body;
  EXPECT_NE(health.body.find("check renderd: no heartbeat yet"), std::string::npos) << health.body;
  EXPECT_NE(health.body.find("check index: ok"), std::string::npos) << health.body;
  EXPECT_NE(health.body.find("check archive-writable: ok"), std::string::npos) << health.body;
  EXPECT_NE(health.body.find("check free-space: ok"), std::string::npos) << health.body;

  node.startRenderd();
  ASSERT_TRUE(eventually([&] { return node.get("/health").status == 200; }, std::chrono::seconds(20)))
      << node.get("/health").body << node.logs();
  EXPECT_EQ(node.get("/health").body.substr(0, 3), "ok\n");

  // /metrics: a lab key only.
  EXPECT_EQ(node.get("/metrics").status, 401);
  EXPECT_EQ(node.get("/metrics", clinic).status, 403);
  const Node::Http before = node.get("/metrics", lab);
  ASSERT_EQ(before.status, 200) << before.body;
  EXPECT_NE(before.body.find("# TYPE divitor_store_duration_seconds histogram"), std::string::npos) << before.body;
  EXPECT_EQ(sample(before.body, "divitor_instances_stored_total"), 0);

  const SyntheticSeries s = series(1, 6);
  const auto files = ingest::testing::writeSyntheticSeries(s, node.dir() / "send");
  const auto sent = node.storescu(files);
  ASSERT_EQ(sent.exitCode, 0) << sent.out << sent.err;
  const auto again = node.storescu(files);  // the same instances: duplicates
  ASSERT_EQ(again.exitCode, 0) << again.out << again.err;

  Node::Http after;
  ASSERT_TRUE(eventually(
      [&] {
        after = node.get("/metrics", lab);
        return sample(after.body, "divitor_series_total{result=\"complete\"}") >= 1;
      },
      std::chrono::seconds(20)))
      << after.body << node.logs();
  EXPECT_EQ(sample(after.body, "divitor_instances_stored_total"), 6);
  EXPECT_EQ(sample(after.body, "divitor_store_duplicates_total"), 6);
  EXPECT_EQ(sample(after.body, "divitor_associations_total{result=\"accepted\"}"), 2);
  EXPECT_EQ(sample(after.body, "divitor_associations_open"), 0);
  EXPECT_EQ(sample(after.body, "divitor_store_duration_seconds_count"), 12);
  EXPECT_EQ(sample(after.body, "divitor_store_duration_seconds_bucket{le=\"+Inf\"}"), 12);
  std::uintmax_t bytes = 0;
  for (const auto& f : files) bytes += std::filesystem::file_size(f);
  // Stored files carry what was sent (meta header rewritten): within a few hundred bytes each.
  EXPECT_NEAR(sample(after.body, "divitor_store_bytes_total"), static_cast<double>(bytes), 6 * 512.0);
  EXPECT_GT(sample(after.body, "divitor_disk_free_bytes"), 0);
  EXPECT_EQ(sample(after.body, "divitor_disk_below_floor"), 0);
  EXPECT_GE(sample(after.body, "divitor_query_requests_total{code=\"200\"}"), 3);
  EXPECT_GE(sample(after.body, "divitor_query_requests_total{code=\"401\"}"), 1);
  EXPECT_GE(sample(after.body, "divitor_query_requests_total{code=\"403\"}"), 1);
  // renderd's gauges, one series per render host.
  const auto hosts = archive::readHeartbeats(node.archive());
  ASSERT_EQ(hosts.size(), 1u);
  ASSERT_TRUE(hosts[0].beat) << hosts[0].error;
  const std::string host = "{host=\"" + archive::ownerHost(hosts[0].beat->owner) + "\"}";
  EXPECT_GT(sample(after.body, "divitor_renderd_heartbeat_timestamp_seconds" + host), 0) << after.body;
  EXPECT_GE(sample(after.body, "divitor_render_jobs{state=\"pending\"}"), 0);
  EXPECT_GE(sample(after.body, "divitor_night_jobs_total" + host), 0) << after.body;

  // A stopped renderd: its heartbeat grows old and /health says how old.
  EXPECT_EQ(node.stopRenderd(), 0) << node.logs();
  const auto beats = archive::readHeartbeats(node.archive());
  ASSERT_EQ(beats.size(), 1u);
  ASSERT_TRUE(beats[0].beat) << beats[0].error;
  archive::Heartbeat beat = *beats[0].beat;
  const std::filesystem::path hostFile = beats[0].file;
  EXPECT_EQ(hostFile, archive::heartbeatPath(node.archive(), archive::ownerHost(beat.owner)));
  beat.at = archive::systemNow() - 120000;
  archive::writeHeartbeat(hostFile, beat);
  health = node.get("/health");
  EXPECT_EQ(health.status, 503);
  EXPECT_NE(health.body.find("check renderd: last heartbeat 12"), std::string::npos) << health.body;
  // A second render host that beats: the lab's night goes on, healthy again; each host is
  // its own series in /metrics.
  archive::Heartbeat other = beat;
  other.owner = "render-b:77";
  other.at = archive::systemNow();
  other.stages["mandible/surface"].observe(3.5);
  archive::writeHeartbeat(archive::heartbeatPath(node.archive(), "render-b"), other);
  health = node.get("/health");
  EXPECT_EQ(health.status, 200) << health.body;
  const Node::Http twoHosts = node.get("/metrics", lab);
  EXPECT_EQ(sample(twoHosts.body,
                   "divitor_render_stage_duration_seconds_count{host=\"render-b\",stage=\"mandible/surface\"}"),
            1)
      << twoHosts.body;
  EXPECT_EQ(sample(twoHosts.body,
                   "divitor_render_stage_duration_seconds_bucket{host=\"render-b\",stage=\"mandible/surface\",le=\"2.5\"}"),
            0);
  EXPECT_EQ(sample(twoHosts.body,
                   "divitor_render_stage_duration_seconds_bucket{host=\"render-b\",stage=\"mandible/surface\",le=\"5\"}"),
            1);
  std::filesystem::remove(archive::heartbeatPath(node.archive(), "render-b"));
  // A heartbeat file that is not one: the reason names it.
  divitor::testing::writeFile(hostFile, "at=soon\n");
  health = node.get("/health");
  EXPECT_EQ(health.status, 503);
  EXPECT_NE(health.body.find(hostFile.filename().string() + ":1"), std::string::npos) << health.body;
  EXPECT_EQ(node.get("/health", "").status, 503);
  EXPECT_EQ(node.stopScp(), 0) << node.logs();
}

}  // namespace
}  // namespace divitor::ops::testing
