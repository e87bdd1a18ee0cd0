// The Prometheus text exposition of the metrics registry.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "core/error/error.h"
#include "core/metrics/registry.h"

namespace divitor::metrics {
namespace {

TEST(Registry, RendersCountersGaugesAndCumulativeHistograms) {
  Registry r;
  r.counter("divitor_x_total", "things", {{"status", "A700"}}).inc();
  r.counter("divitor_x_total", "things", {{"status", "A700"}}).inc(2);
  r.counter("divitor_x_total", "things", {{"status", "C000"}}).inc();
  r.gauge("divitor_free_bytes", "free").set(1.5e9);
  Histogram& h = r.histogram("divitor_seconds", "latency", {0.1, 1, 10});
  for (double v : {0.05, 0.1, 0.5, 5.0, 50.0}) h.observe(v);
  const std::string page = r.render();
  EXPECT_NE(page.find("# HELP divitor_x_total things\n# TYPE divitor_x_total counter\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_x_total{status=\"A700\"} 3\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_x_total{status=\"C000\"} 1\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_free_bytes 1500000000\n"), std::string::npos) << page;
  // le is inclusive: 0.1 falls into the 0.1 bucket.
  EXPECT_NE(page.find("divitor_seconds_bucket{le=\"0.1\"} 2\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_seconds_bucket{le=\"1\"} 3\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_seconds_bucket{le=\"10\"} 4\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_seconds_bucket{le=\"+Inf\"} 5\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_seconds_sum 55.65\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_seconds_count 5\n"), std::string::npos) << page;
}

// Another process's histogram (renderd's stage durations) replaces the counts wholesale.
TEST(Registry, AnAssignedHistogramRendersTheGivenCountsAndAWrongSizeIsABug) {
  Registry r;
  Histogram& h = r.histogram("divitor_stage_seconds", "stages", {1, 10}, {{"stage", "manifest"}});
  h.observe(0.5);
  h.assign({2, 0, 3}, 42.5);
  const std::string page = r.render();
  EXPECT_NE(page.find("divitor_stage_seconds_bucket{stage=\"manifest\",le=\"1\"} 2\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_stage_seconds_bucket{stage=\"manifest\",le=\"10\"} 2\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_stage_seconds_bucket{stage=\"manifest\",le=\"+Inf\"} 5\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_stage_seconds_sum{stage=\"manifest\"} 42.5\n"), std::string::npos) << page;
  EXPECT_NE(page.find("divitor_stage_seconds_count{stage=\"manifest\"} 5\n"), std::string::npos) << page;
  EXPECT_THROW(h.assign({1, 2}, 1), Error);
}

TEST(Registry, LabelValuesAreEscapedAndBadNamesAreBugs) {
  Registry r;
  r.gauge("g", "a \"help\"\nline", {{"path", "a\\b\"c\nd"}}).set(1);
  const std::string page = r.render();
  EXPECT_NE(page.find("g{path=\"a\\\\b\\\"c\\nd\"} 1\n"), std::string::npos) << page;
  EXPECT_NE(page.find("# HELP g a \"help\"\\nline\n"), std::string::npos) << page;
  EXPECT_THROW(r.counter("bad name", "x"), Error);
  EXPECT_THROW(r.counter("ok", "x", {{"bad-label", "v"}}), Error);
  EXPECT_THROW(r.counter("g", "now a counter"), Error);
  EXPECT_THROW(Histogram({1, 1}), Error);
}

TEST(Registry, CollectorsRunAtEachScrapeAndAFailingOneIsSkipped) {
  Registry r;
  int scrapes = 0;
  r.addCollector([&](Registry& reg) { reg.gauge("scrapes", "n").set(++scrapes); });
  r.addCollector([](Registry&) { throw Error(ErrorKind::Io, "disk", "gone"); });
  EXPECT_NE(r.render().find("scrapes 1\n"), std::string::npos);
  EXPECT_NE(r.render().find("scrapes 2\n"), std::string::npos);
}

TEST(Registry, ConcurrentUpdatesAreAllCounted) {
  Registry r;
  Counter& c = r.counter("n_total", "n");
  Histogram& h = r.histogram("h", "h", latencyBounds());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 10000; ++i) {
        c.inc();
        h.observe(0.003);
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(c.value(), 40000);
  EXPECT_EQ(h.count(), 40000u);
  EXPECT_EQ(h.cumulative(h.bounds().size()), 40000u);
  EXPECT_EQ(h.cumulative(1), 0u);  // 0.003 > 0.0025
  EXPECT_EQ(h.cumulative(2), 40000u);
}

}  // namespace
}  // namespace divitor::metrics
