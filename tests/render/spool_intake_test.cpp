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

TEST(SpoolIntake, ExamCodeComesFromTheFileName) {
  EXPECT_EQ(examCodeOfBatchFile("/x/E-1.render.xml"), "E-1");
  EXPECT_EQ(examCodeOfBatchFile("/x/.render.xml"), "");
  EXPECT_EQ(examCodeOfBatchFile("/x/E1.xml"), "");
}

TEST(SpoolIntake, HandDroppedFileGetsOneJobAndItsExam) {
  TempDir dir;
  archive::SqliteIndex index(dir / "index.sqlite");
  const fs::path pending = dir / "pending";
  fs::create_directories(pending);
  writeFile(pending / "HAND1.render.xml", kBatch);
  auto r = takeSpoolFiles(pending, dir / "rejected", index, archive::systemNow());
  ASSERT_EQ(r.added, std::vector<std::string>{"HAND1"});
  const auto exam = index.findExam("HAND1");
  ASSERT_TRUE(exam);
  EXPECT_EQ(exam->clinic.value_or(""), "North");
  EXPECT_EQ(index.listRenderJobs(archive::JobState::Pending).size(), 1u);
  // Taken once: a second scan adds nothing.
  r = takeSpoolFiles(pending, dir / "rejected", index, archive::systemNow());
  EXPECT_TRUE(r.added.empty());
  EXPECT_EQ(index.listRenderJobs(std::nullopt).size(), 1u);
}

TEST(SpoolIntake, ChangedFileAfterItsJobFinishedIsTakenAgain) {
  TempDir dir;
  archive::SqliteIndex index(dir / "index.sqlite");
  const fs::path pending = dir / "pending";
  fs::create_directories(pending);
  writeFile(pending / "HAND1.render.xml", kBatch);
  takeSpoolFiles(pending, dir / "rejected", index, archive::systemNow());
  auto job = index.claimRenderJob("me:1", archive::systemNow(), std::chrono::seconds(60));
  ASSERT_TRUE(job);
  ASSERT_TRUE(index.finishRenderJob(job->id, "me:1", archive::systemNow()));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeFile(pending / "HAND1.render.xml", kBatch);  // re-written: a re-scan of the exam
  const auto r = takeSpoolFiles(pending, dir / "rejected", index, archive::systemNow());
  EXPECT_EQ(r.added, std::vector<std::string>{"HAND1"});
  EXPECT_EQ(index.listRenderJobs(archive::JobState::Pending).size(), 1u);
}

TEST(SpoolIntake, BadNamesAreRejectedAndMalformedFilesStillGetAJob) {
  TempDir dir;
  archive::SqliteIndex index(dir / "index.sqlite");
  const fs::path pending = dir / "pending";
  fs::create_directories(pending);
  writeFile(pending / "-bad name.render.xml", kBatch);
  writeFile(pending / "BROKEN.render.xml", "<render-batch");
  writeFile(pending / "notes.txt", "ignored");
  const auto r = takeSpoolFiles(pending, dir / "rejected", index, archive::systemNow());
  EXPECT_EQ(r.rejected, std::vector<std::string>{"-bad name.render.xml"});
  EXPECT_TRUE(fs::exists(dir / "rejected" / "-bad name.render.xml"));
  EXPECT_EQ(r.added, std::vector<std::string>{"BROKEN"});
  EXPECT_FALSE(index.findExam("BROKEN")->clinic.has_value());
  EXPECT_TRUE(fs::exists(pending / "notes.txt"));
}

}  // namespace divitor::render
