#include "scp/query/burst_log.h"

#include <cstdio>

namespace divitor::scp {

BurstLog::BurstLog(std::string what, std::chrono::milliseconds quiet, std::chrono::milliseconds longest)
    : what_(std::move(what)), quiet_(quiet), longest_(longest) {}

int BurstLog::record(const std::string& address, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  auto it = bursts_.find(address);
  if (it == bursts_.end()) {
    const std::string key = bursts_.size() < kMaxAddresses ? address : std::string("other addresses");
    it = bursts_.try_emplace(key, Burst{now, now, 0}).first;
  }
  it->second.last = now;
  return ++it->second.count;
}

std::string BurstLog::line(const std::string& address, const Burst& b) const {
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", std::chrono::duration<double>(b.last - b.first).count());
  return std::to_string(b.count) + " " + what_ + " from " + address + " in " + seconds + " s";
}

std::vector<std::string> BurstLog::takeFinished(Clock::time_point now) {
  std::vector<std::string> lines;
  std::lock_guard lock(mutex_);
  for (auto it = bursts_.begin(); it != bursts_.end();) {
    if (now - it->second.last >= quiet_ || now - it->second.first >= longest_) {
      lines.push_back(line(it->first, it->second));
      it = bursts_.erase(it);
    } else {
      ++it;
    }
  }
  return lines;
}

std::vector<std::string> BurstLog::takeAll() {
  std::vector<std::string> lines;
  std::lock_guard lock(mutex_);
  for (const auto& [address, burst] : bursts_) lines.push_back(line(address, burst));
  bursts_.clear();
  return lines;
}

}  // namespace divitor::scp
