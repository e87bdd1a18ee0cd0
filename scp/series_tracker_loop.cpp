#include "scp/series_tracker_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace divitor::scp {

std::chrono::milliseconds trackerInterval(std::chrono::milliseconds stable) {
  return std::clamp(stable / 4, std::chrono::milliseconds(200), std::chrono::milliseconds(5000));
}

SeriesTrackerLoop::SeriesTrackerLoop(ingest::SeriesTracker& tracker, std::chrono::milliseconds interval,
                                     ScpMetrics& metrics)
    : tracker_(tracker), interval_(interval), metrics_(metrics) {}

SeriesTrackerLoop::~SeriesTrackerLoop() { stop(); }

void SeriesTrackerLoop::start() { thread_ = std::thread([this] { run(); }); }

void SeriesTrackerLoop::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SeriesTrackerLoop::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    if (liveness_) liveness_->beat();
    try {
      for (const ingest::SeriesCompletion& c : tracker_.poll(archive::systemNow())) {
        if (c.again) {
          spdlog::info("series {}: instances arrived while it completed with {}: it completes again", c.seriesUid,
                       c.instances);
          continue;
        }
        for (const std::string& w : c.warnings) spdlog::warn("series {}: {}", c.seriesUid, w);
        (c.ok ? metrics_.seriesCompleted : metrics_.seriesFailed).inc();
        if (!c.ok) {
          spdlog::error("series {}: failed: {}", c.seriesUid, c.error);
          continue;
        }
        spdlog::info("series {}: complete, {} instances, exam {}, arch {}{}", c.seriesUid, c.instances, c.examCode,
                     c.arch ? batch::archName(*c.arch) : "unknown",
                     c.splitSlice ? " split at slice " + std::to_string(*c.splitSlice) : "");
        if (c.batchFile) spdlog::info("exam {}: both arches present, render batch {} written, job queued", c.examCode, c.batchFile->string());
      }
    } catch (const std::exception& e) {
      spdlog::error("series tracker: {}", e.what());
    }
    lock.lock();
    wake_.wait_for(lock, interval_, [this] { return stopping_; });
  }
}

}  // namespace divitor::scp
