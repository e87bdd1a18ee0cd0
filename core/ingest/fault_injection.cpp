#include "core/ingest/fault_injection.h"

#include <charconv>
#include <cstdlib>
#include <string>
#include <thread>

#include "core/error/error.h"

namespace divitor::ingest {

namespace {

std::int64_t parseCount(std::string_view value, std::string_view flag) {
  std::int64_t n = -1;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (ec != std::errc{} || end != value.data() + value.size() || n < 0) {
    throwBadInput("DIVITOR_FAULT", std::string(flag) + ": not a non-negative integer: '" + std::string(value) + "'");
  }
  return n;
}

}  // namespace

FaultPlan FaultPlan::parse(std::string_view spec) {
  FaultPlan plan;
  while (!spec.empty()) {
    const size_t comma = spec.find(',');
    const std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    const size_t colon = item.find(':');
    if (colon == std::string_view::npos) throwBadInput("DIVITOR_FAULT", "expected flag:value, got '" + std::string(item) + "'");
    const std::string_view flag = item.substr(0, colon), value = item.substr(colon + 1);
    if (flag == "write-fail-after") {
      plan.writeFailAfter = parseCount(value, flag);
    } else if (flag == "write-fail-count") {
      plan.writeFailCount = parseCount(value, flag);
    } else if (flag == "store-delay-ms") {
      plan.storeDelay = std::chrono::milliseconds(parseCount(value, flag));
    } else if (flag == "sync-delay-ms") {
      plan.syncDelay = std::chrono::milliseconds(parseCount(value, flag));
    } else if (flag == "stall-listener-after-ms") {
      plan.listenerStallAfter = std::chrono::milliseconds(parseCount(value, flag));
    } else {
      throwBadInput("DIVITOR_FAULT", "unknown flag '" + std::string(flag) + "'");
    }
  }
  return plan;
}

FaultPlan FaultPlan::fromEnvironment() {
  const char* spec = std::getenv("DIVITOR_FAULT");
  return spec ? parse(spec) : FaultPlan{};
}

bool FaultInjector::nextStoreFails() {
  if (!plan_.writeFailAfter) return false;
  const std::int64_t n = stores_.fetch_add(1);
  if (n < *plan_.writeFailAfter) return false;
  return !plan_.writeFailCount || n < *plan_.writeFailAfter + *plan_.writeFailCount;
}

void FaultInjector::delayStore() const {
  if (plan_.storeDelay.count() > 0) std::this_thread::sleep_for(plan_.storeDelay);
}

void FaultInjector::delaySync() const {
  if (plan_.syncDelay.count() > 0) std::this_thread::sleep_for(plan_.syncDelay);
}

}  // namespace divitor::ingest
