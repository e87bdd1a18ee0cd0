#pragma once
// What every association worker shares: the config, the durable store, the count of
// associations in progress, and the stop flags. DcmSCPPool constructs its workers with
// no arguments, so the workers find the one service through StorageService::current().
#include <atomic>
#include <cstdint>

#include "core/archive/disk_floor.h"
#include "core/config/config.h"
#include "core/ingest/durable_store.h"
#include "scp/scp_metrics.h"

namespace divitor::scp {

class StorageService {
 public:
  StorageService(const config::ScpConfig& scp, ingest::DurableStore& store, ScpMetrics& metrics, archive::DiskFloor& floor)
      : scp_(scp), store_(store), metrics_(metrics), floor_(floor) {}

  // Installs this service for the pool's workers; cleared by the destructor.
  void install();
  ~StorageService();
  static StorageService& current();  // precondition: one is installed

  const config::ScpConfig& scp() const { return scp_; }
  ingest::DurableStore& store() { return store_; }
  ScpMetrics& metrics() { return metrics_; }
  // Below <archive min-free>: new C-STOREs are answered A700 (C-ECHO and queries go on).
  archive::DiskFloor& floor() { return floor_; }

  std::uint64_t nextAssociationId() { return ++associations_; }
  // Admission against max-associations: true and counted when there is room.
  bool admit();
  void release() {
    active_.fetch_sub(1);
    metrics_.associationsOpen.add(-1);
  }
  int active() const { return active_.load(); }

  // Stop: no new associations; once abortInFlight is set, running ones end at their next command.
  void requestAbortInFlight() { abortInFlight_.store(true); }
  bool abortInFlight() const { return abortInFlight_.load(); }

 private:
  config::ScpConfig scp_;
  ingest::DurableStore& store_;
  ScpMetrics& metrics_;
  archive::DiskFloor& floor_;
  std::atomic<std::uint64_t> associations_{0};
  std::atomic<int> active_{0};
  std::atomic<bool> abortInFlight_{false};
};

}  // namespace divitor::scp
