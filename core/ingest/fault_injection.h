#pragma once
// Fault flags for tests (like storescp's --abort-during): failures injected into the
// durable store through this one plan, read from the environment in ONE place.
//   DIVITOR_FAULT="write-fail-after:N[,write-fail-count:M][,store-delay-ms:D][,sync-delay-ms:S]"
//   write-fail-after:N   the first N stores succeed, then the file's sync fails as on a full
//                        disk (after a new instance's index row was written, which is undone)
//   write-fail-count:M   ... for M stores only (default: every later store), then succeed again
//   store-delay-ms:D     sleep D ms before each store commits (widens crash windows)
//   sync-delay-ms:S      sleep S ms before each received file's fdatasync (a slow disk; shows
//                        which stores sync their file and which do not)
//   stall-listener-after-ms:L  the DICOM listener stops turning L ms after start, as if stuck
//                        (what the watchdog must notice)
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

namespace divitor::ingest {

struct FaultPlan {
  std::optional<std::int64_t> writeFailAfter;
  std::optional<std::int64_t> writeFailCount;
  std::chrono::milliseconds storeDelay{0};
  std::chrono::milliseconds syncDelay{0};
  std::optional<std::chrono::milliseconds> listenerStallAfter;
  bool any() const {
    return writeFailAfter.has_value() || storeDelay.count() > 0 || syncDelay.count() > 0 || listenerStallAfter.has_value();
  }

  // Throws BadInput "DIVITOR_FAULT: ..." on an unknown flag or a malformed number.
  static FaultPlan parse(std::string_view spec);
  // The plan from DIVITOR_FAULT; no plan when unset or empty.
  static FaultPlan fromEnvironment();
};

// Counts stores and says which one must fail; thread-safe.
class FaultInjector {
 public:
  explicit FaultInjector(FaultPlan plan) : plan_(plan) {}
  // Called once per store, before its writes; true: this store must fail as on a full disk.
  bool nextStoreFails();
  void delayStore() const;
  void delaySync() const;

 private:
  FaultPlan plan_;
  std::atomic<std::int64_t> stores_{0};
};

}  // namespace divitor::ingest
