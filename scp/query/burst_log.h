#pragma once
// Events that an attacker can repeat thousands of times a second (a wrong API key, a
// connection answered 503) are counted per peer address and logged once per burst, with
// the count, instead of one line each: a burst ends when its address has been quiet for
// `quiet` (or has lasted `longest`, so that an endless one is still reported).
#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace divitor::scp {

class BurstLog {
 public:
  using Clock = std::chrono::steady_clock;
  // what: the event in the plural, e.g. "requests with a wrong or missing API key".
  explicit BurstLog(std::string what, std::chrono::milliseconds quiet = std::chrono::seconds(2),
                    std::chrono::milliseconds longest = std::chrono::seconds(60));

  // Counts one event from address; returns the count of its burst so far (1: the first).
  // Thread-safe. At most kMaxAddresses are told apart; beyond, they share one entry.
  int record(const std::string& address, Clock::time_point now);
  // One line per finished burst ("12 requests with ... from 10.0.0.5 in 3.1 s"), removed.
  std::vector<std::string> takeFinished(Clock::time_point now);
  // Every burst, finished or not (at stop).
  std::vector<std::string> takeAll();

  static constexpr std::size_t kMaxAddresses = 10000;

 private:
  struct Burst {
    Clock::time_point first, last;
    int count = 0;
  };
  std::string line(const std::string& address, const Burst& b) const;

  std::string what_;
  std::chrono::milliseconds quiet_, longest_;
  std::mutex mutex_;
  std::map<std::string, Burst> bursts_;
};

}  // namespace divitor::scp
