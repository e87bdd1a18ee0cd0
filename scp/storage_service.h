#pragma once
// What every association worker shares: the config, the durable store, the count of
// associations in progress, and the stop flags. DcmSCPPool constructs its workers with
// no arguments, so the workers find the one service through StorageService::current().
#include <atomic>
#include <cstdint>

#include "core/config/config.h"
#include "core/ingest/durable_store.h"

namespace divitor::scp {

class StorageService {
 public:
  StorageService(const config::ScpConfig& scp, ingest::DurableStore& store) : scp_(scp), store_(store) {}

  // Installs this service for the pool's workers; cleared by the destructor.
  void install();
  ~StorageService();
  static StorageService& current();  // precondition: one is installed

  const config::ScpConfig& scp() const { return scp_; }
  ingest::DurableStore& store() { return store_; }

  std::uint64_t nextAssociationId() { return ++associations_; }
  // Admission against max-associations: true and counted when there is room.
  bool admit();
  void release() { active_.fetch_sub(1); }
  int active() const { return active_.load(); }

  // Stop: no new associations; once abortInFlight is set, running ones end at their next command.
  void requestAbortInFlight() { abortInFlight_.store(true); }
  bool abortInFlight() const { return abortInFlight_.load(); }

 private:
  config::ScpConfig scp_;
  ingest::DurableStore& store_;
  std::atomic<std::uint64_t> associations_{0};
  std::atomic<int> active_{0};
  std::atomic<bool> abortInFlight_{false};
};

}  // namespace divitor::scp
