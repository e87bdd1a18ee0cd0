#pragma once
// The thread that polls the index for stable series and completes them (core/ingest's
// SeriesTracker does the work; this only wires it to the clock and the log).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/ingest/series_tracker.h"
#include "daemon/liveness.h"
#include "scp/scp_metrics.h"

namespace divitor::scp {

class SeriesTrackerLoop {
 public:
  // Polls every `interval` (a quarter of stable-seconds, at most 5 s, at least 200 ms).
  SeriesTrackerLoop(ingest::SeriesTracker& tracker, std::chrono::milliseconds interval, ScpMetrics& metrics);
  ~SeriesTrackerLoop();
  // Beaten on every poll; before start().
  void setLiveness(daemon::Liveness::Loop& loop) { liveness_ = &loop; }
  void start();
  void stop();  // waits for a completion in progress to finish

 private:
  void run();
  ingest::SeriesTracker& tracker_;
  std::chrono::milliseconds interval_;
  ScpMetrics& metrics_;
  daemon::Liveness::Loop* liveness_ = nullptr;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
};

std::chrono::milliseconds trackerInterval(std::chrono::milliseconds stable);

}  // namespace divitor::scp
