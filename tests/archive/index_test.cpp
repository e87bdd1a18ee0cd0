#include "core/archive/archive_index.h"

#include <gtest/gtest.h>

#include <thread>

#include <atomic>

#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

using batch::Arch;

TEST_P(IndexTest, FreshIndexIsAtTheLatestSchema) { EXPECT_EQ(index->schemaVersion(), kSchemaVersion); }

TEST_P(IndexTest, RecordArrivalCreatesPatientStudySeriesInstance) {
  const auto r = index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  EXPECT_EQ(r.outcome, ArrivalResult::Inserted);
  EXPECT_TRUE(r.seriesCreated);
  EXPECT_EQ(r.instance.sopInstanceUid, "1.2.3.1");
  EXPECT_EQ(r.instance.seriesUid, "1.2.3");
  EXPECT_EQ(r.instance.path, "dicom/1.2/1.2.3/1.2.3.1.dcm");
  EXPECT_EQ(r.instance.size, 1000);
  EXPECT_EQ(r.instance.callingAe, "CT01");
  EXPECT_EQ(r.instance.receivedAt, 1000);
  EXPECT_EQ(r.series.state, SeriesState::Receiving);
  EXPECT_EQ(r.series.instanceCount, 1);
  EXPECT_EQ(r.series.firstArrival, 1000);
  EXPECT_EQ(r.series.lastArrival, 1000);
  EXPECT_EQ(r.series.studyUid, "1.2");
  EXPECT_EQ(r.series.patientId, "P1");
  EXPECT_EQ(r.series.description, "Maxilla");
  EXPECT_EQ(r.series.number, 1);
  EXPECT_EQ(r.series.directory, "dicom/1.2/1.2.3");
  EXPECT_FALSE(r.series.arch);

  const auto study = index->findStudy("1.2");
  ASSERT_TRUE(study);
  EXPECT_EQ(study->accessionNumber, "ACC1");
  EXPECT_EQ(study->date, "20260101");
  const auto patient = index->findPatient("P1");
  ASSERT_TRUE(patient);
  EXPECT_EQ(patient->name, "Doe^Jane");
  EXPECT_EQ(study->patientId, patient->id);
  EXPECT_EQ(index->findInstance("1.2.3.1"), r.instance);
  EXPECT_EQ(index->findSeries("1.2.3"), r.series);
  EXPECT_FALSE(index->findInstance("9.9"));
  EXPECT_FALSE(index->findSeries("9.9"));
}

TEST_P(IndexTest, ArrivalsTouchTheSeries) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  const auto r = index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.2", 5000), DuplicateAction::Keep);
  EXPECT_FALSE(r.seriesCreated);
  EXPECT_EQ(r.series.instanceCount, 2);
  EXPECT_EQ(r.series.firstArrival, 1000);
  EXPECT_EQ(r.series.lastArrival, 5000);
  // An instance stamped earlier (a slow association) never moves lastArrival back.
  const auto late = index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.3", 3000), DuplicateAction::Keep);
  EXPECT_EQ(late.series.lastArrival, 5000);
  EXPECT_EQ(late.series.instanceCount, 3);
  EXPECT_TRUE(index->touchSeries("1.2.3", 9000));
  EXPECT_EQ(index->findSeries("1.2.3")->lastArrival, 9000);
  EXPECT_TRUE(index->touchSeries("1.2.3", 100));
  EXPECT_EQ(index->findSeries("1.2.3")->lastArrival, 9000);
  EXPECT_FALSE(index->touchSeries("7.7", 100));
  const auto list = index->listSeriesInstances("1.2.3");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].sopInstanceUid, "1.2.3.1");
  EXPECT_EQ(list[2].sopInstanceUid, "1.2.3.3");
}

TEST_P(IndexTest, DuplicateKeptOrReplaced) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  auto again = makeArrival("1.2", "1.2.3", "1.2.3.1", 2000);
  again.fingerprint = "xxh3-128:" + std::string(32, 'b');
  again.size = 2000;
  const auto kept = index->recordArrival(again, DuplicateAction::Keep);
  EXPECT_EQ(kept.outcome, ArrivalResult::Duplicate);
  EXPECT_EQ(kept.instance.fingerprint, "xxh3-128:" + std::string(32, 'a'));  // the existing row, for comparison
  EXPECT_EQ(kept.series.lastArrival, 1000);                // not touched
  EXPECT_EQ(kept.series.instanceCount, 1);

  const auto replaced = index->recordArrival(again, DuplicateAction::Replace);
  EXPECT_EQ(replaced.outcome, ArrivalResult::Replaced);
  EXPECT_EQ(replaced.instance.fingerprint, "xxh3-128:" + std::string(32, 'b'));
  EXPECT_EQ(replaced.instance.size, 2000);
  EXPECT_EQ(replaced.series.instanceCount, 1);
  EXPECT_EQ(replaced.series.lastArrival, 2000);
  EXPECT_EQ(index->findInstance("1.2.3.1")->fingerprint, "xxh3-128:" + std::string(32, 'b'));
}

TEST_P(IndexTest, ReplacementMovingToAnotherSeriesFixesBothCounts) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.2", 1000), DuplicateAction::Keep);
  const auto moved = index->recordArrival(makeArrival("1.2", "1.2.4", "1.2.3.1", 2000), DuplicateAction::Replace);
  EXPECT_EQ(moved.series.seriesUid, "1.2.4");
  EXPECT_EQ(moved.series.instanceCount, 1);
  EXPECT_EQ(index->findSeries("1.2.3")->instanceCount, 1);
}

TEST_P(IndexTest, MissingUidsAreRefused) {
  auto a = makeArrival("1.2", "1.2.3", "", 1);
  EXPECT_THROW(index->recordArrival(a, DuplicateAction::Keep), Error);
  a = makeArrival("", "1.2.3", "1.1", 1);
  EXPECT_THROW(index->recordArrival(a, DuplicateAction::Keep), Error);
}

// Several SCP nodes poll one index: one claim per series at a time, from another
// connection too; an expired claim is taken over; completing or failing ends it.
TEST_P(IndexTest, OneNodeAtATimeClaimsASeriesAndAnExpiredClaimIsTakenOver) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  index->recordArrival(makeArrival("1.2", "1.2.4", "1.2.4.1", 1000), DuplicateAction::Keep);
  const auto other = openAnother();
  const std::chrono::milliseconds lease(60000);
  EXPECT_TRUE(index->claimSeries("1.2.3", "node-a:1", 2000, lease));
  EXPECT_FALSE(other->claimSeries("1.2.3", "node-b:2", 2001, lease)) << "held by node-a";
  EXPECT_FALSE(index->claimSeries("1.2.3", "node-a:1", 2002, lease)) << "a claim is not re-entrant";
  EXPECT_TRUE(other->claimSeries("1.2.4", "node-b:2", 2003, lease)) << "another series is free";
  EXPECT_FALSE(other->claimSeries("1.2.3", "node-b:2", 62000, lease)) << "until the lease has passed";
  EXPECT_TRUE(other->claimSeries("1.2.3", "node-b:2", 62001, lease)) << "node-a died mid-completion";
  other->markSeriesComplete("1.2.3", "dicom/1.2/1.2.3/series.xml");
  EXPECT_FALSE(index->claimSeries("1.2.3", "node-a:1", 70000, lease)) << "complete: nothing to claim";
  index->markSeriesFailed("1.2.4", "missing-slices: 1 gap");
  // A new instance puts a series back to receiving, unclaimed: it completes again.
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.2", 80000), DuplicateAction::Keep);
  EXPECT_TRUE(index->claimSeries("1.2.3", "node-a:1", 90000, lease));
  EXPECT_FALSE(index->claimSeries("9.9.9", "node-a:1", 90000, lease)) << "no such series";
  EXPECT_THROW(index->claimSeries("1.2.3", "", 90000, lease), Error);
}

// An instance that arrives (on another node) while a series completes is not lost: the
// completion does not take, the claim ends and the series completes again with it.
TEST_P(IndexTest, ACompletionOverTakenByAnArrivalLeavesTheSeriesReceiving) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.2", 1100), DuplicateAction::Keep);
  const std::chrono::milliseconds lease(60000);
  ASSERT_TRUE(index->claimSeries("1.2.3", "node-a:1", 5000, lease));
  openAnother()->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.3", 900), DuplicateAction::Keep);  // a slow clock
  EXPECT_FALSE(index->completeSeriesIfUnchanged("1.2.3", "dicom/1.2/1.2.3/series.xml", 2, 1100));
  EXPECT_EQ(index->findSeries("1.2.3")->state, SeriesState::Receiving);
  EXPECT_TRUE(index->claimSeries("1.2.3", "node-b:2", 5001, lease)) << "the claim ended";
  openAnother()->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.2", 6000), DuplicateAction::Replace);
  EXPECT_FALSE(index->completeSeriesIfUnchanged("1.2.3", "dicom/1.2/1.2.3/series.xml", 3, 1100)) << "replaced since";
  ASSERT_TRUE(index->claimSeries("1.2.3", "node-b:2", 7000, lease));
  EXPECT_TRUE(index->completeSeriesIfUnchanged("1.2.3", "dicom/1.2/1.2.3/series.xml", 3, 6000));
  EXPECT_EQ(index->findSeries("1.2.3")->state, SeriesState::Complete);
  EXPECT_THROW(index->completeSeriesIfUnchanged("9.9", "x", 1, 1), Error);
}

// Claims racing from many connections at once: exactly one wins each series.
TEST_P(IndexTest, ConcurrentClaimsGiveEachSeriesToOneNode) {
  for (int s = 0; s < 10; ++s)
    index->recordArrival(makeArrival("1.2", "1.2." + std::to_string(s), "1.2.9." + std::to_string(s), 1000),
                         DuplicateAction::Keep);
  std::atomic<int> wins[10] = {};
  std::vector<std::thread> nodes;
  for (int n = 0; n < 4; ++n) {
    nodes.emplace_back([&, n] {
      const auto mine = openAnother();
      for (int s = 0; s < 10; ++s)
        if (mine->claimSeries("1.2." + std::to_string(s), "node-" + std::to_string(n) + ":1", 2000,
                              std::chrono::milliseconds(60000)))
          ++wins[s];
    });
  }
  for (auto& t : nodes) t.join();
  for (int s = 0; s < 10; ++s) EXPECT_EQ(wins[s].load(), 1) << "series 1.2." << s;
}

TEST_P(IndexTest, StableSeriesAndCompletion) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  index->recordArrival(makeArrival("1.2", "1.2.4", "1.2.4.1", 5000), DuplicateAction::Keep);
  EXPECT_TRUE(index->listStableSeries(999).empty());
  auto stable = index->listStableSeries(1000);  // last_arrival <= cutoff
  ASSERT_EQ(stable.size(), 1u);
  EXPECT_EQ(stable[0].seriesUid, "1.2.3");
  stable = index->listStableSeries(10000);
  ASSERT_EQ(stable.size(), 2u);
  EXPECT_EQ(stable[0].seriesUid, "1.2.3");  // oldest first

  index->markSeriesComplete("1.2.3", "dicom/1.2/1.2.3/series.xml");
  index->setSeriesArch("1.2.3", Arch::Maxillary);
  index->markSeriesFailed("1.2.4", "missing-slices: 3 gaps");
  EXPECT_TRUE(index->listStableSeries(10000).empty());
  auto s = index->findSeries("1.2.3");
  EXPECT_EQ(s->state, SeriesState::Complete);
  EXPECT_EQ(s->headerPath, "dicom/1.2/1.2.3/series.xml");
  EXPECT_EQ(s->arch, Arch::Maxillary);
  EXPECT_EQ(index->findSeries("1.2.4")->state, SeriesState::Failed);
  EXPECT_EQ(index->findSeries("1.2.4")->error, "missing-slices: 3 gaps");
  index->setSeriesArch("1.2.3", std::nullopt);
  EXPECT_FALSE(index->findSeries("1.2.3")->arch);

  // A late instance puts a complete series back to receiving.
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.9", 20000), DuplicateAction::Keep);
  EXPECT_EQ(index->findSeries("1.2.3")->state, SeriesState::Receiving);
  EXPECT_EQ(index->listStableSeries(20000).size(), 1u);

  EXPECT_THROW(index->markSeriesComplete("9.9", "x"), Error);
  EXPECT_THROW(index->markSeriesFailed("9.9", "x"), Error);
  EXPECT_THROW(index->setSeriesArch("9.9", Arch::Both), Error);
}

TEST_P(IndexTest, StableStateSurvivesReopen) {
  // The restart case: the last arrival is in the index, not in memory.
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  reopen();
  const auto stable = index->listStableSeries(31000);
  ASSERT_EQ(stable.size(), 1u);
  EXPECT_EQ(stable[0].lastArrival, 1000);
  EXPECT_EQ(index->findInstance("1.2.3.1")->path, "dicom/1.2/1.2.3/1.2.3.1.dcm");
}

TEST_P(IndexTest, ListAndRemoveInstances) {
  for (int i = 1; i <= 5; ++i)
    index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3." + std::to_string(i), i), DuplicateAction::Keep);
  auto page = index->listInstances(0, 2);
  ASSERT_EQ(page.size(), 2u);
  page = index->listInstances(page.back().id, 10);
  ASSERT_EQ(page.size(), 3u);
  EXPECT_EQ(page.back().sopInstanceUid, "1.2.3.5");
  EXPECT_TRUE(index->listInstances(page.back().id, 10).empty());
  EXPECT_TRUE(index->removeInstance("1.2.3.2"));
  EXPECT_FALSE(index->removeInstance("1.2.3.2"));
  EXPECT_FALSE(index->findInstance("1.2.3.2"));
  EXPECT_EQ(index->findSeries("1.2.3")->instanceCount, 4);
}

TEST_P(IndexTest, ExamMatchedByAccession) {
  const auto a = index->upsertExamForStudy({"ACC1", "ACC1", "P1", "Doe^Jane", "20260101", "1.2"}, 100);
  EXPECT_EQ(a.code, "ACC1");
  EXPECT_EQ(a.state, ExamState::Receiving);
  EXPECT_EQ(a.accessionNumber, "ACC1");
  EXPECT_EQ(a.patientName, "Doe^Jane");
  EXPECT_EQ(a.createdAt, 100);
  EXPECT_FALSE(a.clinic);
  EXPECT_FALSE(a.receipt);
  // A second study (the other arch sent as its own study) with the same accession: same exam.
  const auto b = index->upsertExamForStudy({"ACC1", "ACC1", "P1", "Doe^Jane", "20260101", "1.5"}, 200);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.studyUid, "1.2");  // filled once, not overwritten
  EXPECT_EQ(b.updatedAt, 200);
}

TEST_P(IndexTest, ExamMatchedByPatientAndDate) {
  const auto a = index->upsertExamForStudy({"P1-20260101", "", "P1", "", "20260101", "1.2"}, 100);
  const auto b = index->upsertExamForStudy({"P1-20260101-x", "", "P1", "Doe", "20260101", "1.3"}, 200);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.code, "P1-20260101");
  EXPECT_EQ(b.patientName, "Doe");  // an empty field is filled
  const auto c = index->upsertExamForStudy({"P1-20260102", "", "P1", "", "20260102", "1.4"}, 300);
  EXPECT_NE(c.id, a.id);
  // An exam with an accession is never matched by patient + date.
  const auto d = index->upsertExamForStudy({"ACC9", "ACC9", "P2", "", "20260105", "1.6"}, 400);
  const auto e = index->upsertExamForStudy({"P2-20260105", "", "P2", "", "20260105", "1.7"}, 500);
  EXPECT_NE(d.id, e.id);
  // A code already taken by another exam is an error, not a silent merge.
  EXPECT_THROW(index->upsertExamForStudy({"ACC9", "", "P3", "", "20260106", "1.8"}, 600), Error);
  EXPECT_THROW(index->upsertExamForStudy({"../etc", "", "P3", "", "20260106", "1.8"}, 600), Error);
}

TEST_P(IndexTest, ReceiptBeforeTheScan) {
  const auto registered =
      index->registerReceipt("ACC7", {"North", "P7", "Roe^Ann", "20260110", "20260120", "fragile"}, 50);
  EXPECT_EQ(registered.state, ExamState::Registered);
  EXPECT_EQ(registered.clinic, "North");
  ASSERT_TRUE(registered.receipt);
  EXPECT_EQ(registered.receipt->notes, "fragile");
  EXPECT_EQ(registered.receiptAt, 50);
  EXPECT_EQ(registered.patientId, "P7");
  // The scan arrives with the accession the lab registered as the exam code.
  const auto scanned = index->upsertExamForStudy({"ACC7", "ACC7", "P7", "Roe^Ann", "20260111", "1.9"}, 100);
  EXPECT_EQ(scanned.id, registered.id);
  EXPECT_EQ(scanned.state, ExamState::Receiving);
  EXPECT_EQ(scanned.accessionNumber, "ACC7");
  EXPECT_EQ(scanned.studyDate, "20260111");
  EXPECT_EQ(scanned.clinic, "North");
}

TEST_P(IndexTest, ReceiptAfterTheScanSetsTheClinic) {
  index->upsertExamForStudy({"ACC1", "ACC1", "P1", "Doe^Jane", "20260101", "1.2"}, 100);
  const auto e = index->registerReceipt("ACC1", {"South", "", "", "20260102", "", ""}, 200);
  EXPECT_EQ(e.state, ExamState::Receiving);
  EXPECT_EQ(e.clinic, "South");
  EXPECT_EQ(e.patientName, "Doe^Jane");
  const auto none = index->registerReceipt("ACC1", {"", "", "", "", "", ""}, 300);
  EXPECT_FALSE(none.clinic);  // an empty clinic: only the lab sees it
  EXPECT_THROW(index->registerReceipt("a/b", {}, 1), Error);
}

TEST_P(IndexTest, SupplementaryFields) {
  index->upsertExamForStudy({"ACC1", "ACC1", "P1", "", "20260101", "1.2"}, 100);
  index->setExamFields("ACC1", {{"box", "17"}, {"technician", "M. K."}}, 200);
  auto e = index->findExam("ACC1");
  EXPECT_EQ(e->supplementary, (std::map<std::string, std::string>{{"box", "17"}, {"technician", "M. K."}}));
  EXPECT_EQ(e->updatedAt, 200);
  index->setExamFields("ACC1", {{"box", ""}, {"technician", "J"}}, 300);
  e = index->findExam("ACC1");
  EXPECT_EQ(e->supplementary, (std::map<std::string, std::string>{{"technician", "J"}}));
  EXPECT_THROW(index->setExamFields("NOPE", {{"a", "b"}}, 1), Error);
  EXPECT_THROW(index->setExamFields("ACC1", {{"", "b"}}, 1), Error);
}

TEST_P(IndexTest, SeriesAttachToExams) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  index->recordArrival(makeArrival("1.2", "1.2.4", "1.2.4.1", 2000), DuplicateAction::Keep);
  const auto exam = index->upsertExamForStudy({"ACC1", "ACC1", "P1", "", "20260101", "1.2"}, 100);
  index->attachSeriesToExam("1.2.3", "ACC1");
  index->attachSeriesToExam("1.2.4", "ACC1");
  const auto series = index->listExamSeries("ACC1");
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].seriesUid, "1.2.3");
  EXPECT_EQ(series[0].examId, exam.id);
  EXPECT_TRUE(index->listExamSeries("NOPE").empty());
  EXPECT_THROW(index->attachSeriesToExam("1.2.3", "NOPE"), Error);
  EXPECT_THROW(index->attachSeriesToExam("9.9", "ACC1"), Error);
}

TEST_P(IndexTest, ExamState) {
  index->upsertExamForStudy({"ACC1", "ACC1", "P1", "", "20260101", "1.2"}, 100);
  index->setExamState("ACC1", ExamState::Finished, 500);
  EXPECT_EQ(index->findExam("ACC1")->state, ExamState::Finished);
  EXPECT_THROW(index->setExamState("NOPE", ExamState::Finished, 500), Error);
  EXPECT_FALSE(index->findExam("NOPE"));
}

TEST_P(IndexTest, Clinics) {
  const std::string keyA(64, '1'), keyB(64, '2'), keyC(64, '3');
  const auto a = index->addClinic("North", ClinicRole::Clinic, keyA, 10);
  EXPECT_EQ(a.name, "North");
  EXPECT_EQ(a.role, ClinicRole::Clinic);
  EXPECT_FALSE(a.revoked);
  index->addClinic("Lab", ClinicRole::Lab, keyB, 20);
  EXPECT_EQ(index->findClinicByKeyHash(keyA)->name, "North");
  EXPECT_EQ(index->findClinicByKeyHash(keyB)->role, ClinicRole::Lab);
  EXPECT_FALSE(index->findClinicByKeyHash(keyC));
  EXPECT_TRUE(index->revokeClinic("North", 30));
  EXPECT_FALSE(index->revokeClinic("North", 31));
  EXPECT_FALSE(index->revokeClinic("Nobody", 31));
  EXPECT_FALSE(index->findClinicByKeyHash(keyA));
  const auto clinics = index->listClinics();
  ASSERT_EQ(clinics.size(), 2u);
  EXPECT_EQ(clinics[0].name, "Lab");
  EXPECT_TRUE(clinics[1].revoked);
  EXPECT_EQ(clinics[1].revokedAt, 30);
  // Adding again issues a new key: the old one stays dead, the clinic is active again.
  const auto again = index->addClinic("North", ClinicRole::Clinic, keyC, 40);
  EXPECT_EQ(again.id, a.id);
  EXPECT_FALSE(again.revoked);
  EXPECT_FALSE(index->findClinicByKeyHash(keyA));
  EXPECT_EQ(index->findClinicByKeyHash(keyC)->name, "North");
  EXPECT_THROW(index->addClinic("", ClinicRole::Clinic, std::string(64, '4'), 1), Error);
  EXPECT_THROW(index->addClinic("X", ClinicRole::Clinic, "not-a-hash", 1), Error);
  EXPECT_THROW(index->addClinic("Y", ClinicRole::Clinic, keyB, 1), Error);  // a key hash is unique
}

}  // namespace
}  // namespace divitor::archive

namespace divitor::archive {
namespace {

TEST_P(IndexTest, KeptDuplicateUnderAnotherSeriesLeavesNoEmptySeries) {
  index->recordArrival(makeArrival("1.2", "1.2.3", "1.2.3.1", 1000), DuplicateAction::Keep);
  const auto r = index->recordArrival(makeArrival("1.7", "1.7.3", "1.2.3.1", 2000), DuplicateAction::Keep);
  EXPECT_EQ(r.outcome, ArrivalResult::Duplicate);
  EXPECT_EQ(r.series.seriesUid, "1.2.3");
  EXPECT_FALSE(index->findSeries("1.7.3"));
  EXPECT_FALSE(index->findStudy("1.7"));
  EXPECT_EQ(index->listStableSeries(100000).size(), 1u);
}

DIVITOR_ON_BOTH_BACKENDS(IndexTest);

}  // namespace
}  // namespace divitor::archive
