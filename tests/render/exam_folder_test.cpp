// The staging folder's one writer: a failed stage's files are undone, and sealing leaves
// every file listed (and synced) with the missing outputs, empty folders gone.
#include "core/render/exam_folder.h"

#include <gtest/gtest.h>

#include "core/protocol/exam_manifest.h"
#include "tests/testing/testing.h"

namespace divitor::render {
namespace {

namespace fs = std::filesystem;

TEST(ExamFolder, RollbackRemovesOnlyWhatTheFailedStageMade) {
  testing::TempDir tmp;
  fs::create_directories(tmp / "cuts");
  testing::writeFile(tmp / "maxillary.stl", "kept");
  std::vector<std::string> recorded{"maxillary.stl"};
  const ExamFolder folder(tmp.path());
  const ExamFolder::Mark mark = folder.mark(recorded);
  testing::writeFile(tmp / "cuts/half-written.stl", "half");
  testing::writeFile(tmp / "maxillary.stl", "kept, rewritten by nobody else");
  recorded.push_back("cuts/half-written.stl");
  folder.rollback(mark, recorded);
  EXPECT_FALSE(fs::exists(tmp / "cuts/half-written.stl"));
  EXPECT_TRUE(fs::exists(tmp / "maxillary.stl"));
  EXPECT_EQ(recorded, std::vector<std::string>{"maxillary.stl"});
}

TEST(ExamFolder, SealListsEveryFileAndTheMissingOutputsAndDropsEmptyFolders) {
  testing::TempDir tmp;
  for (const char* sub : {"cuts", "snapshots", "volume/empty"}) fs::create_directories(tmp / sub);
  testing::writeFile(tmp / "cuts/a.stl", "a");
  testing::writeFile(tmp / "render.xml", "<render-batch/>");
  const ExamFolder folder(tmp.path());
  const std::vector<protocol::MissingOutput> missing{{"snapshots", "maxillary", "maxillary/snapshots", "injected"}};
  const protocol::ExamManifest sealed = folder.seal("E1", {{"w", "1.000", "mm", 11, "maxillary", ""}}, missing);
  EXPECT_FALSE(fs::exists(tmp / "snapshots"));
  EXPECT_FALSE(fs::exists(tmp / "volume"));
  ASSERT_EQ(sealed.files.size(), 2u);
  EXPECT_EQ(sealed.files[0].name, "cuts/a.stl");
  EXPECT_EQ(sealed.files[1].name, "render.xml");
  EXPECT_EQ(sealed.missing, missing);
  EXPECT_EQ(protocol::readExamManifest(tmp.path()), sealed);
}

}  // namespace
}  // namespace divitor::render
