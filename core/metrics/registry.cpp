#include "core/metrics/registry.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include "core/error/error.h"

namespace divitor::metrics {

namespace {

bool validName(const std::string& name, bool label) {
  static const std::regex metric("[a-zA-Z_:][a-zA-Z0-9_:]*"), labelName("[a-zA-Z_][a-zA-Z0-9_]*");
  return std::regex_match(name, label ? labelName : metric);
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  if (v == std::floor(v) && std::fabs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string escape(const std::string& text, bool quotes) {
  std::string out;
  for (char c : text) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '"' && quotes) out += "\\\"";
    else out += c;
  }
  return out;
}

// The label set with one more label (a histogram's le), rendered.
std::string withLabel(const std::string& rendered, const std::string& name, const std::string& value) {
  const std::string extra = name + "=\"" + value + "\"";
  if (rendered.empty()) return "{" + extra + "}";
  return rendered.substr(0, rendered.size() - 1) + "," + extra + "}";
}

}  // namespace

std::string renderLabels(const Labels& labels) {
  if (labels.empty()) return "";
  std::string out = "{";
  for (const auto& [name, value] : labels) {
    if (!validName(name, true)) throw Error(ErrorKind::Internal, "metrics", "invalid label name '" + name + "'");
    if (out.size() > 1) out += ",";
    out += name + "=\"" + escape(value, true) + "\"";
  }
  return out + "}";
}

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), buckets_(std::make_unique<std::atomic<std::uint64_t>[]>(bounds_.size() + 1)) {
  if (!std::is_sorted(bounds_.begin(), bounds_.end()) ||
      std::adjacent_find(bounds_.begin(), bounds_.end()) != bounds_.end())
    throw Error(ErrorKind::Internal, "metrics", "histogram bounds must ascend strictly");
}

void Histogram::observe(double v) {
  const std::size_t i = static_cast<std::size_t>(std::lower_bound(bounds_.begin(), bounds_.end(), v) - bounds_.begin());
  buckets_[i].fetch_add(1, std::memory_order_relaxed);
  sum_.fetch_add(v, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
}

void Histogram::assign(const std::vector<std::uint64_t>& perBucket, double sum) {
  if (perBucket.size() != bounds_.size() + 1)
    throw Error(ErrorKind::Internal, "metrics", "assign: " + std::to_string(perBucket.size()) + " bucket counts for " +
                                                    std::to_string(bounds_.size() + 1) + " buckets");
  std::uint64_t count = 0;
  for (std::size_t i = 0; i < perBucket.size(); ++i) {
    buckets_[i].store(perBucket[i], std::memory_order_relaxed);
    count += perBucket[i];
  }
  sum_.store(sum, std::memory_order_relaxed);
  count_.store(count, std::memory_order_relaxed);
}

std::uint64_t Histogram::cumulative(std::size_t i) const {
  std::uint64_t total = 0;
  for (std::size_t k = 0; k <= std::min(i, bounds_.size()); ++k) total += buckets_[k].load(std::memory_order_relaxed);
  return total;
}

std::vector<double> latencyBounds() {
  return {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};
}

Registry::Family& Registry::family(const std::string& name, const std::string& help, Type type) {
  if (!validName(name, false)) throw Error(ErrorKind::Internal, "metrics", "invalid metric name '" + name + "'");
  auto [it, added] = families_.try_emplace(name, Family{type, help, {}, {}, {}});
  if (!added && it->second.type != type)
    throw Error(ErrorKind::Internal, "metrics", "metric '" + name + "' registered with two types");
  return it->second;
}

Counter& Registry::counter(const std::string& name, const std::string& help, const Labels& labels) {
  const std::lock_guard lock(mutex_);
  auto& slot = family(name, help, Type::Counter).counters[renderLabels(labels)];
  if (!slot) slot = std::make_unique<Counter>();
  return *slot;
}

Gauge& Registry::gauge(const std::string& name, const std::string& help, const Labels& labels) {
  const std::lock_guard lock(mutex_);
  auto& slot = family(name, help, Type::Gauge).gauges[renderLabels(labels)];
  if (!slot) slot = std::make_unique<Gauge>();
  return *slot;
}

Histogram& Registry::histogram(const std::string& name, const std::string& help, const std::vector<double>& bounds,
                               const Labels& labels) {
  const std::lock_guard lock(mutex_);
  auto& slot = family(name, help, Type::Histogram).histograms[renderLabels(labels)];
  if (!slot) slot = std::make_unique<Histogram>(bounds);
  return *slot;
}

void Registry::addCollector(std::function<void(Registry&)> collect) {
  const std::lock_guard lock(mutex_);
  collectors_.push_back(std::move(collect));
}

std::string Registry::render() {
  const std::lock_guard scrape(renderMutex_);
  std::vector<std::function<void(Registry&)>> collectors;
  {
    const std::lock_guard lock(mutex_);
    collectors = collectors_;
  }
  for (const auto& collect : collectors) {
    try {
      collect(*this);
    } catch (const std::exception&) {
      // This scrape shows the collector's gauges as they were; /health reports the cause.
    }
  }
  const std::lock_guard lock(mutex_);
  std::string out;
  static const char* kTypeName[] = {"counter", "gauge", "histogram"};
  for (const auto& [name, f] : families_) {
    out += "# HELP " + name + " " + escape(f.help, false) + "\n";
    out += "# TYPE " + name + " " + kTypeName[static_cast<int>(f.type)] + "\n";
    for (const auto& [labels, c] : f.counters) out += name + labels + " " + number(c->value()) + "\n";
    for (const auto& [labels, g] : f.gauges) out += name + labels + " " + number(g->value()) + "\n";
    for (const auto& [labels, h] : f.histograms) {
      for (std::size_t i = 0; i <= h->bounds().size(); ++i) {
        const std::string le = i < h->bounds().size() ? number(h->bounds()[i]) : "+Inf";
        out += name + "_bucket" + withLabel(labels, "le", le) + " " + std::to_string(h->cumulative(i)) + "\n";
      }
      out += name + "_sum" + labels + " " + number(h->sum()) + "\n";
      out += name + "_count" + labels + " " + std::to_string(h->count()) + "\n";
    }
  }
  return out;
}

}  // namespace divitor::metrics
