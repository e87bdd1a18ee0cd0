#pragma once
// Counters, gauges and histograms of a daemon, rendered in the Prometheus text exposition
// format (version 0.0.4). No sockets here: the query endpoint serves render() at /metrics.
// A series is found or created by name and labels once (at start-up or first use) and
// then updated lock-free; render() takes the registry's lock.
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace divitor::metrics {

using Labels = std::vector<std::pair<std::string, std::string>>;

class Counter {
 public:
  void inc(double by = 1) { value_.fetch_add(by, std::memory_order_relaxed); }
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0};
};

class Gauge {
 public:
  void set(double v) { value_.store(v, std::memory_order_relaxed); }
  void add(double by) { value_.fetch_add(by, std::memory_order_relaxed); }
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0};
};

// Cumulative buckets with the given upper bounds (ascending), plus +Inf, a sum and a count.
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void observe(double v);
  // Replaces every count and the sum: a histogram kept by another process (renderd's stage
  // durations, read from its heartbeat). perBucket: not cumulative, bounds().size()+1 of them.
  void assign(const std::vector<std::uint64_t>& perBucket, double sum);
  const std::vector<double>& bounds() const { return bounds_; }
  // Observations <= bounds()[i] (i < bounds().size()), or all of them (i == bounds().size()).
  std::uint64_t cumulative(std::size_t i) const;
  double sum() const { return sum_.load(std::memory_order_relaxed); }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }

 private:
  std::vector<double> bounds_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> buckets_;  // per bucket, not cumulative; last: +Inf
  std::atomic<double> sum_{0};
  std::atomic<std::uint64_t> count_{0};
};

// Bounds for durations in seconds, 1 ms .. 60 s.
std::vector<double> latencyBounds();

class Registry {
 public:
  // Names match [a-zA-Z_:][a-zA-Z0-9_:]*, label names [a-zA-Z_][a-zA-Z0-9_]*; a name keeps
  // the type it was first created with. Violations throw Error(Internal): they are bugs.
  Counter& counter(const std::string& name, const std::string& help, const Labels& labels = {});
  Gauge& gauge(const std::string& name, const std::string& help, const Labels& labels = {});
  Histogram& histogram(const std::string& name, const std::string& help, const std::vector<double>& bounds,
                       const Labels& labels = {});

  // Run by render() first, e.g. to set gauges read from the disk or the index. A collector
  // that throws is skipped for this scrape (its gauges keep their last values).
  void addCollector(std::function<void(Registry&)> collect);

  std::string render();

 private:
  enum class Type { Counter, Gauge, Histogram };
  struct Family {
    Type type;
    std::string help;
    std::map<std::string, std::unique_ptr<Counter>> counters;  // by rendered label set
    std::map<std::string, std::unique_ptr<Gauge>> gauges;
    std::map<std::string, std::unique_ptr<Histogram>> histograms;
  };
  std::mutex mutex_;
  std::map<std::string, Family> families_;
  std::vector<std::function<void(Registry&)>> collectors_;
  std::mutex renderMutex_;  // one scrape at a time (collectors call back into the registry)

  Family& family(const std::string& name, const std::string& help, Type type);
};

// {name="value",...} with \, " and newlines escaped; "" for no labels.
std::string renderLabels(const Labels& labels);

}  // namespace divitor::metrics
