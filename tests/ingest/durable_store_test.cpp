#include "core/ingest/durable_store.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <utility>

#include "core/archive/sqlite_index.h"
#include "core/ingest/dataset_fingerprint.h"
#include "core/ingest/received_instance.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {

namespace fs = std::filesystem;
using divitor::testing::countFiles;
using testing::SyntheticSeries;

namespace {

constexpr const char* kCtImage = "1.2.840.10008.5.1.4.1.1.2";

class DurableStoreTest : public ::testing::Test {
 protected:
  divitor::testing::TempDir tmp{"divitor-store"};
  config::ArchiveConfig archive{tmp.path() / "archive"};
  SyntheticSeries series;

  void SetUp() override { fs::create_directories(archive.root); }

  // A received file as the network layer leaves it in incoming/.
  fs::path received(DurableStore& store, int k, int fill = 1000) {
    SyntheticSeries s = series;
    s.fill = fill;
    s.blocks = {{0, s.slices}};
    const fs::path file = store.newIncomingPath();
    testing::writeSyntheticInstance(s, k, file);
    return file;
  }
  StoreRequest request(const fs::path& file, int k) { return {file, kCtImage, series.sopUid(k), "CT01", ""}; }
  fs::path archived(int k) const { return archive.dicomDir() / series.studyUid / series.seriesUid / (series.sopUid(k) + ".dcm"); }
};

}  // namespace

TEST_F(DurableStoreTest, StoresIndexesAndLeavesNothingInIncoming) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const StoreResult r = store.store(request(received(store, 0), 0));
  EXPECT_EQ(r.outcome, StoreOutcome::Stored) << r.message;
  EXPECT_EQ(dimseStatus(r.outcome), 0x0000);
  EXPECT_EQ(r.seriesUid, series.seriesUid);
  EXPECT_TRUE(fs::is_regular_file(archived(0)));
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  const auto row = index.findInstance(series.sopUid(0));
  ASSERT_TRUE(row);
  EXPECT_EQ(archive.root / row->path, archived(0));
  EXPECT_EQ(row->callingAe, "CT01");
  EXPECT_EQ(row->transferSyntaxUid, "1.2.840.10008.1.2.1");
  EXPECT_EQ(row->fingerprint.size(), 9u + 32u);
  EXPECT_EQ(row->fingerprint.rfind("xxh3-128:", 0), 0u);
  const auto s = index.findSeries(series.seriesUid);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->instanceCount, 1);
  EXPECT_EQ(s->description, "plaster");
}

TEST_F(DurableStoreTest, StoredBytesAreTheReceivedBytes) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const fs::path file = received(store, 3);
  const std::string bytes = divitor::testing::readFile(file);
  ASSERT_EQ(store.store(request(file, 3)).outcome, StoreOutcome::Stored);
  EXPECT_EQ(divitor::testing::readFile(archived(3)), bytes);
}

TEST_F(DurableStoreTest, IdenticalDuplicateIsAcknowledgedAndKeptOnce) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  ASSERT_EQ(store.store(request(received(store, 1), 1)).outcome, StoreOutcome::Stored);
  const StoreResult again = store.store(request(received(store, 1), 1));
  EXPECT_EQ(again.outcome, StoreOutcome::DuplicateIdentical) << again.message;
  EXPECT_EQ(dimseStatus(again.outcome), 0x0000);
  EXPECT_EQ(countFiles(archive.dicomDir()), 1u);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  EXPECT_EQ(index.findSeries(series.seriesUid)->instanceCount, 1);
}

// A slow disk (every received file's fdatasync delayed) shows which stores sync their file:
// a new instance and a kept replacement wait for it; an identical resend is answered without.
TEST_F(DurableStoreTest, AnIdenticalResendIsAnsweredWithoutSyncingItsFile) {
  using Clock = std::chrono::steady_clock;
  constexpr auto kSlowSync = std::chrono::milliseconds(1500);
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::KeepNewer,
                     FaultPlan::parse("sync-delay-ms:" + std::to_string(kSlowSync.count())));
  store.recover();
  const auto timed = [&](const fs::path& file) {
    const Clock::time_point start = Clock::now();
    const StoreResult r = store.store(request(file, 1));
    return std::pair(r, Clock::now() - start);
  };
  const auto [first, firstTime] = timed(received(store, 1, 1000));
  ASSERT_EQ(first.outcome, StoreOutcome::Stored) << first.message;
  EXPECT_GE(firstTime, kSlowSync) << "a new instance is acknowledged only after its file's sync";

  const auto [again, againTime] = timed(received(store, 1, 1000));
  EXPECT_EQ(again.outcome, StoreOutcome::DuplicateIdentical) << again.message;
  EXPECT_LT(againTime, kSlowSync) << "the identical resend waited for a sync of its file";

  const auto [replaced, replacedTime] = timed(received(store, 1, 1500));
  EXPECT_EQ(replaced.outcome, StoreOutcome::Replaced) << replaced.message;
  EXPECT_GE(replacedTime, kSlowSync) << "a resend that is kept is synced before it replaces the stored file";
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
}

TEST_F(DurableStoreTest, DifferentDuplicateRejectedWithWarningUnderRejectPolicy) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const fs::path first = received(store, 1, 1000);
  const std::string firstBytes = divitor::testing::readFile(first);
  ASSERT_EQ(store.store(request(first, 1)).outcome, StoreOutcome::Stored);
  const StoreResult r = store.store(request(received(store, 1, 1500), 1));
  EXPECT_EQ(r.outcome, StoreOutcome::DuplicateRejected);
  EXPECT_EQ(dimseStatus(r.outcome), 0xB006);
  EXPECT_EQ(divitor::testing::readFile(archived(1)), firstBytes);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
}

TEST_F(DurableStoreTest, DifferentDuplicateReplacesUnderKeepNewer) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::KeepNewer);
  store.recover();
  ASSERT_EQ(store.store(request(received(store, 1, 1000), 1)).outcome, StoreOutcome::Stored);
  const std::string oldHash = index.findInstance(series.sopUid(1))->fingerprint;
  const fs::path second = received(store, 1, 1500);
  const std::string secondBytes = divitor::testing::readFile(second);
  const StoreResult r = store.store(request(second, 1));
  EXPECT_EQ(r.outcome, StoreOutcome::Replaced) << r.message;
  EXPECT_EQ(dimseStatus(r.outcome), 0x0000);
  EXPECT_EQ(divitor::testing::readFile(archived(1)), secondBytes);
  EXPECT_NE(index.findInstance(series.sopUid(1))->fingerprint, oldHash);
  EXPECT_EQ(countFiles(archive.dicomDir()), 1u);
}

TEST_F(DurableStoreTest, EqualFingerprintsAreConfirmedByTheBytes) {
  // XXH3 is not collision resistant: a sender could forge a dataset with the stored one's
  // fingerprint. The bytes decide, so the forged one is a different duplicate.
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const fs::path first = received(store, 1, 1000);
  const std::string firstBytes = divitor::testing::readFile(first);
  ASSERT_EQ(store.store(request(first, 1)).outcome, StoreOutcome::Stored);
  StoreRequest forged = request(received(store, 1, 1500), 1);
  forged.fingerprint = index.findInstance(series.sopUid(1))->fingerprint;
  EXPECT_EQ(store.store(forged).outcome, StoreOutcome::DuplicateRejected);
  EXPECT_EQ(divitor::testing::readFile(archived(1)), firstBytes);
}

TEST_F(DurableStoreTest, TheReceiversFingerprintIsTheOneIndexed) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const fs::path file = received(store, 1);
  const std::string computed = datasetFingerprint(file, readReceivedInstance(file).datasetOffset);
  StoreRequest r = request(file, 1);
  r.fingerprint = computed;
  ASSERT_EQ(store.store(r).outcome, StoreOutcome::Stored);
  EXPECT_EQ(index.findInstance(series.sopUid(1))->fingerprint, computed);
  // Without one the store reads the file: the same value.
  ASSERT_EQ(store.store(request(received(store, 2), 2)).outcome, StoreOutcome::Stored);
  EXPECT_EQ(index.findInstance(series.sopUid(2))->fingerprint,
            datasetFingerprint(archived(2), readReceivedInstance(archived(2)).datasetOffset));
}

TEST_F(DurableStoreTest, RowsWithSha256FingerprintsStillRecogniseIdenticalDuplicates) {
  // Rows written before schema v3 hold "sha256:<hex>": another algorithm, so the bytes decide.
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  ASSERT_EQ(store.store(request(received(store, 1), 1)).outcome, StoreOutcome::Stored);
  archive::InstanceRecord row = *index.findInstance(series.sopUid(1));
  const ReceivedInstance stored = readReceivedInstance(archived(1));
  archive::InstanceArrival arrival;
  arrival.studyUid = stored.studyUid;
  arrival.seriesUid = stored.seriesUid;
  arrival.seriesDirectory = fs::path(row.path).parent_path().string();
  arrival.patientId = stored.patientId;
  arrival.sopInstanceUid = row.sopInstanceUid;
  arrival.sopClassUid = row.sopClassUid;
  arrival.transferSyntaxUid = row.transferSyntaxUid;
  arrival.path = row.path;
  arrival.size = row.size;
  arrival.fingerprint = "sha256:" + std::string(64, 'c');
  arrival.receivedAt = row.receivedAt;
  index.recordArrival(arrival, archive::DuplicateAction::Replace);
  EXPECT_EQ(store.store(request(received(store, 1), 1)).outcome, StoreOutcome::DuplicateIdentical);
  EXPECT_EQ(store.store(request(received(store, 1, 1500), 1)).outcome, StoreOutcome::DuplicateRejected);
}

TEST_F(DurableStoreTest, AStoredFileThatNoLongerParsesIsNotAnIdenticalDuplicate) {
  // Its bytes were damaged on disk: a resend of the same dataset replaces it (keep-newer)
  // instead of being acknowledged as already stored.
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::KeepNewer);
  store.recover();
  const fs::path first = received(store, 1);
  const std::string bytes = divitor::testing::readFile(first);
  ASSERT_EQ(store.store(request(first, 1)).outcome, StoreOutcome::Stored);
  divitor::testing::writeFile(archived(1), "not DICOM any more");
  const StoreResult r = store.store(request(received(store, 1), 1));
  EXPECT_EQ(r.outcome, StoreOutcome::Replaced) << r.message;
  EXPECT_EQ(divitor::testing::readFile(archived(1)), bytes);
}

TEST_F(DurableStoreTest, HostileUidsNeverBecomePaths) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  for (const std::string& bad : std::vector<std::string>{"../../../tmp/evil", "1.2..3", "1.2.3/4", std::string(70, '1')}) {
    series.seriesUid = bad;
    const StoreResult r = store.store(request(received(store, 0), 0));
    EXPECT_EQ(r.outcome, StoreOutcome::CannotUnderstand) << bad;
    EXPECT_EQ(dimseStatus(r.outcome), 0xC000);
    EXPECT_NE(r.message.find("invalid UID"), std::string::npos) << r.message;
  }
  EXPECT_EQ(countFiles(archive.dicomDir()), 0u);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  EXPECT_FALSE(fs::exists(tmp.path() / "tmp"));
}

TEST_F(DurableStoreTest, MismatchedRequestIsA900) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  StoreRequest wrongSop = request(received(store, 0), 0);
  wrongSop.sopInstanceUid = "1.2.3.4";
  EXPECT_EQ(store.store(wrongSop).outcome, StoreOutcome::SopMismatch);
  StoreRequest wrongClass = request(received(store, 0), 0);
  wrongClass.sopClassUid = "1.2.840.10008.5.1.4.1.1.7";
  const StoreResult r = store.store(wrongClass);
  EXPECT_EQ(r.outcome, StoreOutcome::SopMismatch);
  EXPECT_EQ(dimseStatus(r.outcome), 0xA900);
  EXPECT_EQ(countFiles(archive.dicomDir()), 0u);
}

TEST_F(DurableStoreTest, GarbageAndTruncatedFilesAreC000) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  store.recover();
  const fs::path garbage = store.newIncomingPath();
  divitor::testing::writeFile(garbage, "this is not DICOM at all, just some bytes\n");
  EXPECT_EQ(store.store(request(garbage, 0)).outcome, StoreOutcome::CannotUnderstand);
  const fs::path good = received(store, 0);
  const std::string bytes = divitor::testing::readFile(good);
  for (size_t cut : {size_t{0}, size_t{10}, size_t{140}, size_t{400}, bytes.size() / 2, bytes.size() - 2}) {
    const fs::path truncated = store.newIncomingPath();
    divitor::testing::writeFile(truncated, bytes.substr(0, cut));
    const StoreResult r = store.store(request(truncated, 0));
    EXPECT_EQ(r.outcome, StoreOutcome::CannotUnderstand) << cut << ": " << r.message;
  }
  fs::remove(good);
  EXPECT_EQ(countFiles(archive.dicomDir()), 0u);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
}

TEST_F(DurableStoreTest, InjectedWriteFailureIsOutOfResourcesAndLeavesNothing) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject, FaultPlan::parse("write-fail-after:1,write-fail-count:1"));
  store.recover();
  EXPECT_EQ(store.store(request(received(store, 0), 0)).outcome, StoreOutcome::Stored);
  const StoreResult failed = store.store(request(received(store, 1), 1));
  EXPECT_EQ(failed.outcome, StoreOutcome::OutOfResources);
  EXPECT_EQ(dimseStatus(failed.outcome), 0xA700);
  EXPECT_NE(failed.message.find("injected"), std::string::npos) << failed.message;
  EXPECT_FALSE(fs::exists(archived(1)));
  EXPECT_FALSE(index.findInstance(series.sopUid(1)));
  EXPECT_EQ(store.store(request(received(store, 2), 2)).outcome, StoreOutcome::Stored);  // the disk is back
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
}

// A resent UID is not synced early; a replacement that is kept after all is synced before
// its rename, and a failing sync there keeps the stored instance as it was.
TEST_F(DurableStoreTest, AReplacementWhoseSyncFailsKeepsTheStoredInstance) {
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::KeepNewer, FaultPlan::parse("write-fail-after:1,write-fail-count:2"));
  store.recover();
  ASSERT_EQ(store.store(request(received(store, 1, 1000), 1)).outcome, StoreOutcome::Stored);
  const std::string firstBytes = divitor::testing::readFile(archived(1));
  const archive::InstanceRecord firstRow = *index.findInstance(series.sopUid(1));
  const StoreResult failed = store.store(request(received(store, 1, 1500), 1));
  EXPECT_EQ(failed.outcome, StoreOutcome::OutOfResources) << failed.message;
  EXPECT_NE(failed.message.find("injected"), std::string::npos) << failed.message;
  EXPECT_EQ(divitor::testing::readFile(archived(1)), firstBytes);
  EXPECT_EQ(index.findInstance(series.sopUid(1))->fingerprint, firstRow.fingerprint);
  EXPECT_EQ(countFiles(archive.dicomDir()), 1u);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  // An identical resend needs no sync at all: acknowledged even while the disk fails.
  const StoreResult again = store.store(request(received(store, 1, 1000), 1));
  EXPECT_EQ(again.outcome, StoreOutcome::DuplicateIdentical) << again.message;
}

TEST_F(DurableStoreTest, RecoveryRemovesLeftoversAndReconcilesIndexAndFiles) {
  {
    archive::SqliteIndex index(archive.indexPath());
    DurableStore store(archive, index, config::DuplicatePolicy::Reject);
    store.recover();
    for (int k = 0; k < 3; ++k) ASSERT_EQ(store.store(request(received(store, k), k)).outcome, StoreOutcome::Stored);
    // A transfer cut off mid-way, a file whose row was lost, a row whose file was lost.
    divitor::testing::writeFile(archive.incomingDir() / "123-9.part", "half a dataset");
    fs::create_directories(archive.incomingDir() / "stray-dir");
    fs::remove(archived(0));
    testing::writeSyntheticInstance(series, 5, archived(5));
    divitor::testing::writeFile(archived(0).parent_path() / "9.9.9.dcm", "not dicom");
  }
  archive::SqliteIndex index(archive.indexPath());
  DurableStore store(archive, index, config::DuplicatePolicy::Reject);
  std::vector<std::string> warnings;
  store.setWarningLogger([&](const std::string& w) { warnings.push_back(w); });
  const RecoveryReport report = store.recover();
  EXPECT_EQ(report.incomingRemoved, 2);
  EXPECT_EQ(report.rowsRemoved, 1);
  EXPECT_EQ(report.filesIndexed, 1);
  EXPECT_EQ(report.filesRefused, 1);
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  EXPECT_FALSE(index.findInstance(series.sopUid(0)));
  EXPECT_TRUE(index.findInstance(series.sopUid(1)));
  EXPECT_TRUE(index.findInstance(series.sopUid(5)));
  EXPECT_EQ(warnings.size(), 3u);
  // Idempotent: a second start finds nothing to do.
  const RecoveryReport again = store.recover();
  EXPECT_EQ(again.incomingRemoved + again.rowsRemoved + again.filesIndexed, 0);
}

}  // namespace divitor::ingest
