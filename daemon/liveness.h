#pragma once
// Which of a daemon's loops still turn. Each loop beats on every turn; the watchdog
// vouches for the daemon (WATCHDOG=1) only while every loop beat within its allowance, so
// systemd restarts a daemon whose DICOM listener, HTTP event loop or series tracker is
// stuck, not only one whose main thread died. Association threads are not loops: one may
// wait on its peer for the network timeout, which is no sign of a stuck daemon.
// Thread-safe: loops are added before they start; beats are lock-free.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace divitor::daemon {

class Liveness {
 public:
  using Clock = std::chrono::steady_clock;

  class Loop {
   public:
    Loop(std::string name, std::chrono::milliseconds allowance, Clock::time_point now);
    void beat(Clock::time_point now = Clock::now());
    const std::string& name() const { return name_; }
    std::chrono::milliseconds allowance() const { return allowance_; }
    Clock::time_point last() const;

   private:
    std::string name_;
    std::chrono::milliseconds allowance_;
    std::atomic<std::int64_t> last_;  // Clock ticks since its epoch
  };

  struct Stall {
    std::string loop;
    std::chrono::milliseconds age;  // since its last beat
  };

  // A loop counts as beaten when added. @pre allowance > 0. The reference stays valid.
  Loop& add(const std::string& name, std::chrono::milliseconds allowance, Clock::time_point now = Clock::now());
  // Loops whose last beat is older than their allowance, in the order they were added.
  std::vector<Stall> stalled(Clock::time_point now = Clock::now()) const;

 private:
  mutable std::mutex mutex_;
  std::deque<Loop> loops_;  // a deque: added loops never move
};

// "listener for 42 s, query for 31 s": a stall list for a log line.
std::string describeStalls(const std::vector<Liveness::Stall>& stalls);

}  // namespace divitor::daemon
