#include "core/render/spool_intake.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/archive/sqlite_index.h"
#include "tests/testing/testing.h"

namespace divitor::render {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::writeFile;

namespace {
const char* kBatch = R"(<render-batch version="1">
  <exam code="HAND1" clinic="North"/>
  <series role="both" series-uid="1.2.3" study-uid="1.2" directory="/nowhere"/>
</render-batch>
)";
}

// A temporary spool/pending folder beside an empty index.
struct Spool {
  TempDir dir;
  archive::SqliteIndex index{dir / "index.sqlite"};
  fs::path pending = dir / "pending";
  Spool() { fs::create_directories(pending); }
};

TEST(SpoolIntake, ExamCodeComesFromTheFileName) {
  EXPECT_EQ(examCodeOfBatchFile("/x/E-1.render.xml"), "E-1");
  EXPECT_EQ(examCodeOfBatchFile("/x/.render.xml"), "");
  EXPECT_EQ(examCodeOfBatchFile("/x/E1.xml"), "");
}

TEST(SpoolIntake, HandDroppedFileGetsOneJobAndItsExam) {
  Spool spool;
  auto& [dir, index, pending] = spool;
  writeFile(pending / "HAND1.render.xml", kBatch);
  auto r = takeSpoolFiles(spoolFolders(pending), index, archive::systemNow(), 0);
  ASSERT_EQ(r.added, std::vector<std::string>{"HAND1"});
  const auto exam = index.findExam("HAND1");
  ASSERT_TRUE(exam);
  EXPECT_EQ(exam->clinic.value_or(""), "North");
  const auto jobs = index.listRenderJobs(archive::JobState::Pending);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(fs::path(jobs[0].batchPath).parent_path(), dir / "taken");
  EXPECT_TRUE(fs::exists(jobs[0].batchPath));
  EXPECT_FALSE(fs::exists(pending / "HAND1.render.xml"));
  // Taken once: a second scan adds nothing.
  r = takeSpoolFiles(spoolFolders(pending), index, archive::systemNow(), 0);
  EXPECT_TRUE(r.added.empty());
  EXPECT_EQ(index.listRenderJobs(std::nullopt).size(), 1u);
}

TEST(SpoolIntake, FileTheScpAlreadyQueuedStaysWhereItIs) {
  Spool spool;
  auto& [dir, index, pending] = spool;
  writeFile(pending / "HAND1.render.xml", kBatch);
  index.registerReceipt("HAND1", {}, archive::systemNow());
  index.addRenderJob("HAND1", (pending / "HAND1.render.xml").string(), archive::systemNow() + 1);
  const auto r = takeSpoolFiles(spoolFolders(pending), index, archive::systemNow() + 1, 0);
  EXPECT_TRUE(r.added.empty());
  EXPECT_TRUE(fs::exists(pending / "HAND1.render.xml"));
}

TEST(SpoolIntake, YoungFilesWaitUntilTheyRest) {
  Spool spool;
  auto& [dir, index, pending] = spool;
  writeFile(pending / "HAND1.render.xml", kBatch);
  const auto now = archive::systemNow();
  EXPECT_TRUE(takeSpoolFiles(spoolFolders(pending), index, now, 2000).added.empty());
  EXPECT_EQ(takeSpoolFiles(spoolFolders(pending), index, now + 2500, 2000).added, std::vector<std::string>{"HAND1"});
}

TEST(SpoolIntake, ChangedFileAfterItsJobFinishedIsTakenAgain) {
  Spool spool;
  auto& [dir, index, pending] = spool;
  writeFile(pending / "HAND1.render.xml", kBatch);
  takeSpoolFiles(spoolFolders(pending), index, archive::systemNow(), 0);
  auto job = index.claimRenderJob("me:1", archive::systemNow(), std::chrono::seconds(60));
  ASSERT_TRUE(job);
  ASSERT_TRUE(index.finishRenderJob(job->id, "me:1", archive::systemNow()));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeFile(pending / "HAND1.render.xml", kBatch);  // dropped again: a re-scan of the exam
  const auto r = takeSpoolFiles(spoolFolders(pending), index, archive::systemNow(), 0);
  EXPECT_EQ(r.added, std::vector<std::string>{"HAND1"});
  EXPECT_EQ(index.listRenderJobs(archive::JobState::Pending).size(), 1u);
}

TEST(SpoolIntake, BadNamesAreRejectedAndMalformedFilesStillGetAJob) {
  Spool spool;
  auto& [dir, index, pending] = spool;
  writeFile(pending / "-bad name.render.xml", kBatch);
  writeFile(pending / "BROKEN.render.xml", "<render-batch");
  writeFile(pending / "notes.txt", "ignored");
  const auto r = takeSpoolFiles(spoolFolders(pending), index, archive::systemNow(), 0);
  EXPECT_EQ(r.rejected, std::vector<std::string>{"-bad name.render.xml"});
  EXPECT_TRUE(fs::exists(dir / "rejected" / "-bad name.render.xml"));
  EXPECT_EQ(r.added, std::vector<std::string>{"BROKEN"});
  EXPECT_FALSE(index.findExam("BROKEN")->clinic.has_value());
  EXPECT_TRUE(fs::exists(pending / "notes.txt"));
}

}  // namespace divitor::render
