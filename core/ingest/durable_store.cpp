#include "core/ingest/durable_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <functional>
#include <system_error>

#include "core/error/error.h"
#include "core/ingest/dataset_fingerprint.h"
#include "core/ingest/durable_file.h"
#include "core/vocabulary/uid.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

fs::path relativeInstancePath(const ReceivedInstance& r) {
  return fs::path("dicom") / r.studyUid / r.seriesUid / (r.sopInstanceUid + ".dcm");
}

void removeQuietly(const fs::path& file) {
  std::error_code ec;
  fs::remove(file, ec);
}

archive::InstanceArrival arrivalOf(const ReceivedInstance& r, const fs::path& relative, std::int64_t size,
                                   const std::string& fingerprint, const std::string& callingAe,
                                   archive::Timestamp receivedAt) {
  archive::InstanceArrival a;
  a.patientId = r.patientId;
  a.patientName = r.patientName;
  a.patientBirthDate = r.patientBirthDate;
  a.patientSex = r.patientSex;
  a.studyUid = r.studyUid;
  a.studyDate = r.studyDate;
  a.studyTime = r.studyTime;
  a.accessionNumber = r.accessionNumber;
  a.studyDescription = r.studyDescription;
  a.seriesUid = r.seriesUid;
  a.modality = r.modality;
  a.seriesDescription = r.seriesDescription;
  a.protocolName = r.protocolName;
  a.bodyPartExamined = r.bodyPartExamined;
  a.seriesNumber = r.seriesNumber;
  a.seriesDirectory = relative.parent_path().string();
  a.sopInstanceUid = r.sopInstanceUid;
  a.sopClassUid = r.sopClassUid;
  a.transferSyntaxUid = r.transferSyntaxUid;
  a.path = relative.string();
  a.size = size;
  a.fingerprint = fingerprint;
  a.callingAe = callingAe;
  a.receivedAt = receivedAt;
  return a;
}

StoreResult result(StoreOutcome outcome, std::string message, const ReceivedInstance* r = nullptr) {
  StoreResult out;
  out.outcome = outcome;
  out.message = std::move(message);
  if (r) {
    out.studyUid = r->studyUid;
    out.seriesUid = r->seriesUid;
  }
  return out;
}

}  // namespace

DurableStore::DurableStore(const config::ArchiveConfig& archive, archive::ArchiveIndex& index,
                           config::DuplicatePolicy policy, FaultPlan faults)
    : archive_(archive), index_(index), policy_(policy), faults_(faults) {}

fs::path DurableStore::newIncomingPath() {
  const std::uint64_t n = incomingCounter_.fetch_add(1);
  return archive_.incomingDir() / (std::to_string(::getpid()) + "-" + std::to_string(n) + ".part");
}

PreparedIncoming DurableStore::prepareIncoming() {
  fs::path file = newIncomingPath();
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);  // mode as DCMTK creates
  if (fd < 0) throwIo(file.string(), "cannot create");
  ::close(fd);
  return PreparedIncoming(std::move(file));
}

void DurableStore::syncReceived(const fs::path& file) const {
  faults_.delaySync();
  syncFile(file);
}

void DurableStore::warn(const std::string& line) const {
  if (warn_) warn_(line);
}

std::mutex& DurableStore::lockFor(const std::string& sopInstanceUid) {
  return sopLocks_[std::hash<std::string>{}(sopInstanceUid) % sopLocks_.size()];
}

StoreResult DurableStore::store(const StoreRequest& request) {
  StoreResult out;
  try {
    out = commit(request);
  } catch (const Error& e) {
    // Io: the disk refused (full, read-only, failing); anything else here is a bug or a
    // broken index, and is answered the same way: nothing was acknowledged.
    out = result(StoreOutcome::OutOfResources, e.what());
  } catch (const std::exception& e) {
    out = result(StoreOutcome::OutOfResources, std::string("store failed: ") + e.what());
  }
  const bool moved = out.outcome == StoreOutcome::Stored || out.outcome == StoreOutcome::Replaced;
  if (!moved) removeQuietly(request.receivedFile);  // consumed: moved away, or not kept
  return out;
}

StoreResult DurableStore::commit(const StoreRequest& request) {
  const fs::path& file = request.receivedFile;
  // The disk works on the file's bytes while this thread reads the header (page cache). A
  // resent instance (its SOP UID already indexed) is most often an identical duplicate, kept
  // once and never synced: its file is synced only if it turns out to be kept.
  const bool resent = index_.findInstance(request.sopInstanceUid).has_value();
  PendingCall fileSynced = resent ? PendingCall() : pool_.run([this, file] { syncReceived(file); });
  ReceivedInstance instance;
  try {
    instance = readReceivedInstance(file, limits_);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Io) throw;
    return result(StoreOutcome::CannotUnderstand, e.what());
  }
  for (const std::string* uid : {&instance.studyUid, &instance.seriesUid, &instance.sopInstanceUid}) {
    if (!vocabulary::isValidUid(*uid)) return result(StoreOutcome::CannotUnderstand, file.string() + ": invalid UID '" + *uid + "'", &instance);
  }
  if (instance.sopInstanceUid != request.sopInstanceUid || instance.sopClassUid != request.sopClassUid) {
    return result(StoreOutcome::SopMismatch,
                  file.string() + ": dataset SOP " + instance.sopClassUid + " / " + instance.sopInstanceUid +
                      " differs from the request's " + request.sopClassUid + " / " + request.sopInstanceUid,
                  &instance);
  }
  faults_.delayStore();
  const bool injectedFailure = faults_.nextStoreFails();  // fails where the disk would: at the sync
  const std::string fingerprint =
      request.fingerprint.empty() ? datasetFingerprint(file, instance.datasetOffset) : request.fingerprint;

  std::lock_guard lock(lockFor(instance.sopInstanceUid));
  const std::optional<archive::InstanceRecord> existing = index_.findInstance(instance.sopInstanceUid);
  const auto awaitFileSync = [&] {
    if (fileSynced.started()) {
      fileSynced.get();
    } else {
      syncReceived(file);
    }
    if (!injectedFailure) return;
    errno = ENOSPC;
    throwIo(file.string(), "injected write failure (DIVITOR_FAULT)");
  };
  if (!existing) return placeNew(request, instance, fingerprint, awaitFileSync, false);
  if (sameDataset(*existing, fingerprint, file, instance)) {
    StoreResult out = result(StoreOutcome::DuplicateIdentical, "SOP " + instance.sopInstanceUid + ": identical duplicate, kept once", &instance);
    out.path = existing->path;
    return out;
  }
  if (policy_ == config::DuplicatePolicy::Reject) {
    return result(StoreOutcome::DuplicateRejected,
                  "SOP " + instance.sopInstanceUid + ": a different dataset with this UID is already stored; new one rejected",
                  &instance);
  }
  StoreResult out = placeNew(request, instance, fingerprint, awaitFileSync, true);
  if (out.outcome == StoreOutcome::Stored) {
    out.outcome = StoreOutcome::Replaced;
    out.message = "SOP " + instance.sopInstanceUid + ": replaced by a newer, different dataset (was " + existing->path + ")";
    if (fs::path(existing->path) != out.path) removeQuietly(archive_.root / existing->path);
  }
  return out;
}

StoreResult DurableStore::placeNew(const StoreRequest& request, const ReceivedInstance& instance,
                                   const std::string& fingerprint, const std::function<void()>& awaitFileSync,
                                   bool replacing) {
  const fs::path& file = request.receivedFile;
  const fs::path relative = relativeInstancePath(instance);
  const fs::path target = archive_.root / relative;
  const fs::path folder = target.parent_path();
  const auto size = static_cast<std::int64_t>(fs::file_size(file));
  const archive::InstanceArrival arrival =
      arrivalOf(instance, relative, size, fingerprint, request.callingAe, archive::systemNow());
  if (replacing) {
    // The row already names a stored instance: rewrite it only once the new file is durable.
    awaitFileSync();
    renameIntoPlace(file, relative);
    directorySync_.sync(folder);
    try {
      index_.recordArrival(arrival, archive::DuplicateAction::Replace);
    } catch (...) {
      removeQuietly(target);  // not acknowledged: do not leave an unindexed file behind
      throw;
    }
  } else {
    // A new row is written while the disk syncs the file: until the outcome is returned
    // nothing is acknowledged, and a crash before the rename leaves a row without its
    // file, which recover() removes.
    index_.recordArrival(arrival, archive::DuplicateAction::Replace);
    try {
      awaitFileSync();  // the bytes are durable before any name under dicom/ points at them
      renameIntoPlace(file, relative);
    } catch (...) {
      unindexQuietly(instance.sopInstanceUid);
      throw;
    }
    try {
      directorySync_.sync(folder);
    } catch (...) {
      unindexQuietly(instance.sopInstanceUid);
      removeQuietly(target);
      throw;
    }
  }
  StoreResult out = result(StoreOutcome::Stored, "SOP " + instance.sopInstanceUid + " stored", &instance);
  out.path = relative;
  return out;
}

bool DurableStore::sameDataset(const archive::InstanceRecord& existing, const std::string& fingerprint,
                               const fs::path& received, const ReceivedInstance& instance) const {
  // Different fingerprints of one algorithm prove different bytes; anything else (equal
  // values, or a row from before schema v3) is settled by the bytes themselves.
  if (comparableFingerprints(existing.fingerprint, fingerprint) && existing.fingerprint != fingerprint) return false;
  const fs::path stored = archive_.root / existing.path;
  std::uint64_t storedOffset = 0;
  try {
    storedOffset = readReceivedInstance(stored, limits_).datasetOffset;
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Io) throw;
    return false;  // the stored file no longer parses: not the dataset that just came
  }
  return sameDatasetBytes(stored, storedOffset, received, instance.datasetOffset);
}

void DurableStore::renameIntoPlace(const fs::path& file, const fs::path& relative) {
  const fs::path target = archive_.root / relative;
  // The series folder exists for all but its first instance: try the rename before mkdir.
  if (::rename(file.c_str(), target.c_str()) == 0) return;
  if (errno != ENOENT) throwIo(target.string(), "cannot rename " + file.string() + " to it");
  createDirectoriesDurably(archive_.root, relative.parent_path());
  renameFile(file, target);
}

void DurableStore::unindexQuietly(const std::string& sopInstanceUid) {
  try {
    index_.removeInstance(sopInstanceUid);
  } catch (const std::exception& e) {
    warn("SOP " + sopInstanceUid + ": cannot remove the index row of a store that failed (" + e.what() +
         "); the next start removes it");
  }
}

RecoveryReport DurableStore::recover() {
  RecoveryReport report;
  for (const fs::path& dir : {archive_.root, archive_.incomingDir(), archive_.dicomDir()}) fs::create_directories(dir);
  for (const fs::directory_entry& entry : fs::directory_iterator(archive_.incomingDir())) {
    fs::remove_all(entry.path());
    ++report.incomingRemoved;
  }
  if (report.incomingRemoved > 0) syncDirectory(archive_.incomingDir());

  archive::RowId after = 0;
  for (;;) {
    const std::vector<archive::InstanceRecord> page = index_.listInstances(after, 1000);
    if (page.empty()) break;
    for (const archive::InstanceRecord& row : page) {
      after = row.id;
      if (fs::is_regular_file(archive_.root / row.path)) continue;
      warn("recovery: " + row.path + ": file missing, index row of SOP " + row.sopInstanceUid + " removed");
      index_.removeInstance(row.sopInstanceUid);
      ++report.rowsRemoved;
    }
  }

  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(archive_.dicomDir())) {
    if (entry.is_regular_file() && entry.path().extension() == ".dcm") indexOrphanFile(entry.path(), report);
  }
  return report;
}

void DurableStore::indexOrphanFile(const fs::path& file, RecoveryReport& report) {
  const fs::path relative = fs::relative(file, archive_.root);
  const std::string sop = file.stem().string();
  if (vocabulary::isValidUid(sop)) {
    const std::optional<archive::InstanceRecord> row = index_.findInstance(sop);
    if (row && fs::path(row->path) == relative) return;
  }
  try {
    const ReceivedInstance instance = readReceivedInstance(file, limits_);
    if (relativeInstancePath(instance) != relative || !vocabulary::isValidUid(instance.studyUid) || !vocabulary::isValidUid(instance.seriesUid)) {
      warn("recovery: " + relative.string() + ": its UIDs do not match its path; left in place, not indexed");
      ++report.filesRefused;
      return;
    }
    struct stat st {};
    archive::Timestamp mtime = archive::systemNow();
    if (::stat(file.c_str(), &st) == 0) mtime = archive::Timestamp{st.st_mtim.tv_sec} * 1000 + st.st_mtim.tv_nsec / 1000000;
    const auto size = static_cast<std::int64_t>(fs::file_size(file));
    index_.recordArrival(arrivalOf(instance, relative, size, datasetFingerprint(file, instance.datasetOffset), "", mtime),
                         archive::DuplicateAction::Replace);
    warn("recovery: " + relative.string() + ": archived file had no index row; indexed");
    ++report.filesIndexed;
  } catch (const Error& e) {
    warn(std::string("recovery: ") + e.what() + "; left in place, not indexed");
    ++report.filesRefused;
  }
}

}  // namespace divitor::ingest
