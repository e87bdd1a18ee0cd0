#include "daemon/liveness.h"

#include "core/error/error.h"

namespace divitor::daemon {

Liveness::Loop::Loop(std::string name, std::chrono::milliseconds allowance, Clock::time_point now)
    : name_(std::move(name)), allowance_(allowance), last_(now.time_since_epoch().count()) {}

void Liveness::Loop::beat(Clock::time_point now) { last_.store(now.time_since_epoch().count(), std::memory_order_relaxed); }

Liveness::Clock::time_point Liveness::Loop::last() const {
  return Clock::time_point(Clock::duration(last_.load(std::memory_order_relaxed)));
}

Liveness::Loop& Liveness::add(const std::string& name, std::chrono::milliseconds allowance, Clock::time_point now) {
  if (allowance.count() <= 0) throw Error(ErrorKind::Internal, "liveness loop '" + name + "'", "the allowance must be positive");
  const std::lock_guard lock(mutex_);
  return loops_.emplace_back(name, allowance, now);
}

std::vector<Liveness::Stall> Liveness::stalled(Clock::time_point now) const {
  const std::lock_guard lock(mutex_);
  std::vector<Stall> out;
  for (const Loop& loop : loops_) {
    const auto age = std::chrono::duration_cast<std::chrono::milliseconds>(now - loop.last());
    if (age > loop.allowance()) out.push_back({loop.name(), age});
  }
  return out;
}

std::string describeStalls(const std::vector<Liveness::Stall>& stalls) {
  std::string out;
  for (const Liveness::Stall& s : stalls) {
    if (!out.empty()) out += ", ";
    out += s.loop + " for " + std::to_string(s.age.count() / 1000) + " s";
  }
  return out;
}

}  // namespace divitor::daemon
