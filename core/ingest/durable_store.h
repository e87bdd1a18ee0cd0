#pragma once
// The durable store behind C-STORE: a received file in archive/incoming/ is fsynced,
// renamed to archive/dicom/<StudyUID>/<SeriesUID>/<SOPInstanceUID>.dcm, its directory
// fsynced and its index row inserted, all before the outcome is returned (and so before
// the C-STORE response goes out). Nothing half-written is ever visible under dicom/.
// Thread-safe: one store serves every association. The disk waits overlap the CPU work:
// the file's fdatasync runs while the dataset is parsed and hashed, the directory's fsync
// (shared by concurrent stores into one folder) while the index row is inserted; the
// outcome still waits for both.
#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>

#include "core/archive/archive_index.h"
#include "core/config/config.h"
#include "core/ingest/blocking_call_pool.h"
#include "core/ingest/directory_group_sync.h"
#include "core/ingest/fault_injection.h"
#include "core/ingest/prepared_incoming.h"
#include "core/ingest/received_instance.h"
#include "core/ingest/store_outcome.h"

namespace divitor::ingest {

struct StoreRequest {
  std::filesystem::path receivedFile;       // in incoming/; always consumed (moved or removed)
  std::string sopClassUid, sopInstanceUid;  // as the C-STORE request announced them
  std::string callingAe;
  std::string fingerprint;  // of the dataset as it was received (DatasetFingerprint); empty: read from the file
};

struct StoreResult {
  StoreOutcome outcome = StoreOutcome::CannotUnderstand;
  std::string message;              // why, for the log (names the file or UID); no patient data
  std::string studyUid, seriesUid;  // when the dataset could be read
  std::filesystem::path path;       // the archived file, relative to the archive root (acknowledged outcomes)
};

struct RecoveryReport {
  int incomingRemoved = 0;  // leftovers of transfers that never completed
  int rowsRemoved = 0;      // index rows whose file is missing
  int filesIndexed = 0;     // archived files that had no row (e.g. index commit lost in a power cut)
  int filesRefused = 0;     // unreadable or misnamed files under dicom/ (left in place, logged)
};

class DurableStore {
 public:
  // Preconditions: archive.root exists; index outlives the store.
  DurableStore(const config::ArchiveConfig& archive, archive::ArchiveIndex& index, config::DuplicatePolicy policy,
               FaultPlan faults = {});

  // A fresh, unique file name in incoming/ for the network layer to receive into.
  std::filesystem::path newIncomingPath();

  // The next C-STORE's incoming file, created now (empty) while the caller waits for that
  // C-STORE (PreparedIncoming). Throws Io when the file cannot be created.
  PreparedIncoming prepareIncoming();

  // Never throws: every failure is an outcome with a message.
  StoreResult store(const StoreRequest& request);

  // At start, before any association: removes incoming/ leftovers, drops index rows whose
  // file is missing, indexes archived files that have no row. Creates the folders.
  RecoveryReport recover();

  // Log lines from recover() and store() that the daemon should print (warnings).
  using Logger = std::function<void(const std::string&)>;
  void setWarningLogger(Logger logger) { warn_ = std::move(logger); }
  // The bounds every received or recovered dataset is checked against before it is parsed.
  // Precondition: set before the first store or recover.
  void setDatasetLimits(const DatasetLimits& limits) { limits_ = limits; }

 private:
  StoreResult commit(const StoreRequest& request);
  // awaitFileSync: waits for the received file's fdatasync, started by commit(), and
  // throws Io when it failed. replacing: a row for this SOP exists (keep-newer), so the
  // index is only written once the rename is durable.
  StoreResult placeNew(const StoreRequest& request, const ReceivedInstance& instance, const std::string& fingerprint,
                       const std::function<void()>& awaitFileSync, bool replacing);
  std::mutex& lockFor(const std::string& sopInstanceUid);
  // Whether the received dataset is the one the row names: fingerprints of one algorithm
  // that differ say no; otherwise the bytes decide (a stored file that no longer parses: no).
  bool sameDataset(const archive::InstanceRecord& existing, const std::string& fingerprint,
                   const std::filesystem::path& received, const ReceivedInstance& instance) const;
  // Renames a received file to its place under the archive root, creating its folders durably.
  void renameIntoPlace(const std::filesystem::path& file, const std::filesystem::path& relative);
  void unindexQuietly(const std::string& sopInstanceUid);
  void syncReceived(const std::filesystem::path& file) const;  // a received file's fdatasync
  void warn(const std::string& line) const;
  void indexOrphanFile(const std::filesystem::path& file, RecoveryReport& report);

  config::ArchiveConfig archive_;
  archive::ArchiveIndex& index_;
  config::DuplicatePolicy policy_;
  FaultInjector faults_;
  Logger warn_;
  DatasetLimits limits_;
  std::atomic<std::uint64_t> incomingCounter_{0};
  std::array<std::mutex, 64> sopLocks_;  // one SOP UID is committed by one thread at a time
  DirectoryGroupSync directorySync_;
  BlockingCallPool pool_;  // last: its destructor waits for calls that use the members above
};

}  // namespace divitor::ingest
