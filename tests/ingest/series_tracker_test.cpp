#include "core/ingest/series_tracker.h"

#include <gtest/gtest.h>

#include "core/archive/sqlite_index.h"
#include "core/batch/render_batch.h"
#include "core/dicom/series_xml.h"
#include "core/ingest/durable_store.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {

namespace fs = std::filesystem;
using testing::SyntheticSeries;

namespace {

class SeriesTrackerTest : public ::testing::Test {
 protected:
  divitor::testing::TempDir tmp{"divitor-tracker"};
  config::ArchiveConfig archive{tmp.path() / "archive"};

  void SetUp() override { fs::create_directories(archive.root); }

  void receive(archive::ArchiveIndex& index, const SyntheticSeries& s) {
    DurableStore store(archive, index, config::DuplicatePolicy::Reject);
    store.recover();
    for (int k = 0; k < s.slices; ++k) {
      const fs::path file = store.newIncomingPath();
      testing::writeSyntheticInstance(s, k, file);
      const StoreResult r = store.store({file, "1.2.840.10008.5.1.4.1.1.2", s.sopUid(k), "CT01", ""});
      ASSERT_EQ(r.outcome, StoreOutcome::Stored) << r.message;
    }
  }
  SeriesTrackerOptions options() const {
    SeriesTrackerOptions o;
    o.stable = std::chrono::milliseconds(1000);
    o.archive = archive;
    return o;
  }
  static SyntheticSeries jaw(const std::string& description, const std::string& suffix) {
    SyntheticSeries s;
    s.description = description;
    s.seriesUid = s.studyUid + "." + suffix;
    s.blocks = {{2, 18}};
    return s;
  }
};

}  // namespace

TEST_F(SeriesTrackerTest, NothingCompletesBeforeStableTime) {
  archive::SqliteIndex index(archive.indexPath());
  receive(index, jaw("Maxillary cast", "1"));
  SeriesTracker tracker(index, options());
  const archive::Timestamp last = index.findSeries(jaw("", "1").seriesUid)->lastArrival;
  EXPECT_TRUE(tracker.poll(last + 500).empty());
  EXPECT_EQ(index.findSeries(jaw("", "1").seriesUid)->state, archive::SeriesState::Receiving);
  const auto done = tracker.poll(last + 1000);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_TRUE(done[0].ok) << done[0].error;
  EXPECT_TRUE(tracker.poll(last + 5000).empty());  // complete once
}

TEST_F(SeriesTrackerTest, TwoSeriesExamWritesTheBatchWhenBothArchesAreComplete) {
  archive::SqliteIndex index(archive.indexPath());
  const SyntheticSeries upper = jaw("Maxillary cast", "1"), lower = jaw("Mandible cast", "2");
  receive(index, upper);
  SeriesTracker tracker(index, options());
  const archive::Timestamp later = archive::systemNow() + 2000;
  auto first = tracker.poll(later);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_TRUE(first[0].ok) << first[0].error;
  EXPECT_EQ(first[0].arch, batch::Arch::Maxillary);
  EXPECT_EQ(first[0].examCode, "ACC1");
  EXPECT_FALSE(first[0].batchFile);  // one arch only: no batch yet
  EXPECT_FALSE(fs::exists(archive.spoolPendingDir() / "ACC1.render.xml"));

  receive(index, lower);
  auto second = tracker.poll(archive::systemNow() + 2000);
  ASSERT_EQ(second.size(), 1u);
  ASSERT_TRUE(second[0].ok) << second[0].error;
  EXPECT_EQ(second[0].arch, batch::Arch::Mandible);
  ASSERT_TRUE(second[0].batchFile);
  EXPECT_EQ(*second[0].batchFile, archive.spoolPendingDir() / "ACC1.render.xml");

  const batch::RenderBatch b = batch::readRenderBatchFile(*second[0].batchFile);
  EXPECT_EQ(b.examCode, "ACC1");
  ASSERT_EQ(b.series.size(), 2u);
  EXPECT_EQ(b.series[0].role, batch::Arch::Maxillary);
  EXPECT_EQ(b.series[0].seriesUid, upper.seriesUid);
  EXPECT_EQ(b.series[0].studyUid, upper.studyUid);
  EXPECT_EQ(b.series[0].instances, 20);
  EXPECT_EQ(b.series[1].role, batch::Arch::Mandible);
  EXPECT_EQ(b.series[1].seriesUid, lower.seriesUid);
  EXPECT_TRUE(fs::is_regular_file(archive.root / b.series[1].header));

  const dicom::GenericHeader h = dicom::readSeriesXml(archive.root / b.series[0].header);
  EXPECT_EQ(h.management.examCode, "ACC1");
  EXPECT_EQ(h.management.arch, "maxillary");
  EXPECT_EQ(h.management.callingAe, "CT01");
  EXPECT_EQ(h.instances.size(), 20u);
  EXPECT_TRUE(h.geometry.valid);

  const auto jobs = index.listRenderJobs(archive::JobState::Pending);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].examCode, "ACC1");
  EXPECT_EQ(index.findExam("ACC1")->state, archive::ExamState::Queued);
}

TEST_F(SeriesTrackerTest, OneSeriesWithBothJawsIsSplitAtTheAirGap) {
  archive::SqliteIndex index(archive.indexPath());
  SyntheticSeries both = jaw("plaster box", "7");
  both.slices = 30;
  both.blocks = {{2, 12}, {18, 28}};
  receive(index, both);
  SeriesTracker tracker(index, options());
  const auto done = tracker.poll(archive::systemNow() + 2000);
  ASSERT_EQ(done.size(), 1u);
  ASSERT_TRUE(done[0].ok) << done[0].error;
  EXPECT_EQ(done[0].arch, batch::Arch::Both);
  EXPECT_EQ(done[0].splitSlice, 15);
  ASSERT_TRUE(done[0].batchFile);
  const batch::RenderBatch b = batch::readRenderBatchFile(*done[0].batchFile);
  ASSERT_EQ(b.series.size(), 1u);
  EXPECT_EQ(b.series[0].role, batch::Arch::Both);
  const dicom::GenericHeader h = dicom::readSeriesXml(archive.root / b.series[0].header);
  EXPECT_EQ(h.management.arch, "both");
  bool splitRecorded = false;
  for (const std::string& w : h.warnings) splitRecorded = splitRecorded || w.rfind("air-gap-split: slice 15", 0) == 0;
  EXPECT_TRUE(splitRecorded);
}

TEST_F(SeriesTrackerTest, UnnamedSingleCastHasNoArchAndNoBatch) {
  archive::SqliteIndex index(archive.indexPath());
  receive(index, jaw("plaster", "3"));
  SeriesTracker tracker(index, options());
  const auto done = tracker.poll(archive::systemNow() + 2000);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_TRUE(done[0].ok) << done[0].error;
  EXPECT_FALSE(done[0].arch);
  EXPECT_FALSE(done[0].batchFile);
}

TEST_F(SeriesTrackerTest, ABrokenSeriesIsMarkedFailedWithTheReason) {
  archive::SqliteIndex index(archive.indexPath());
  SyntheticSeries s = jaw("Maxillary", "4");
  receive(index, s);
  // Slices 5..9 missing from the archive: a gap in the positions.
  for (int k = 5; k < 10; ++k) {
    fs::remove(archive.dicomDir() / s.studyUid / s.seriesUid / (s.sopUid(k) + ".dcm"));
    index.removeInstance(s.sopUid(k));
  }
  SeriesTracker tracker(index, options());
  const auto done = tracker.poll(archive::systemNow() + 2000);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_FALSE(done[0].ok);
  EXPECT_NE(done[0].error.find("missing"), std::string::npos) << done[0].error;
  EXPECT_EQ(index.findSeries(s.seriesUid)->state, archive::SeriesState::Failed);
}

TEST_F(SeriesTrackerTest, ARestartedTrackerCompletesWhatArrivedBeforeTheRestart) {
  const SyntheticSeries s = jaw("Mandible", "5");
  {
    archive::SqliteIndex index(archive.indexPath());
    receive(index, s);
  }  // the process ends before stable time
  archive::SqliteIndex reopened(archive.indexPath());
  SeriesTracker tracker(reopened, options());
  const auto done = tracker.poll(archive::systemNow() + 2000);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_TRUE(done[0].ok) << done[0].error;
  EXPECT_EQ(reopened.findSeries(s.seriesUid)->state, archive::SeriesState::Complete);
}

}  // namespace divitor::ingest
