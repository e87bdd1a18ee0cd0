#include "core/render/exam_publication.h"

#include <gtest/gtest.h>

#include "tests/testing/testing.h"

namespace divitor::render {

namespace fs = std::filesystem;
using testing::readFile;
using testing::TempDir;
using testing::writeFile;

TEST(ExamPublication, StagingIsHiddenAndPublishRenamesIntoPlace) {
  TempDir dir;
  const fs::path exams = dir / "exams";
  const fs::path staging = makeStagingFolder(exams, "E1");
  EXPECT_EQ(staging.filename().string().front(), '.');
  EXPECT_TRUE(fs::is_empty(staging));
  writeFile(staging / "a.stl", "new");
  publishExam(staging, exams, "E1");
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_EQ(readFile(exams / "E1" / "a.stl"), "new");
}

TEST(ExamPublication, ReRenderSwapsTheWholeFolder) {
  TempDir dir;
  const fs::path exams = dir / "exams";
  fs::create_directories(exams / "E1");
  writeFile(exams / "E1" / "old-only.txt", "old");
  writeFile(exams / "E1" / "a.stl", "old");
  const fs::path staging = makeStagingFolder(exams, "E1");
  writeFile(staging / "a.stl", "new");
  publishExam(staging, exams, "E1");
  EXPECT_EQ(readFile(exams / "E1" / "a.stl"), "new");
  EXPECT_FALSE(fs::exists(exams / "E1" / "old-only.txt")) << "no mix of two renders";
  EXPECT_FALSE(fs::exists(staging));
}

TEST(ExamPublication, LeftoversOfDeadWorkersAreRemovedAndExamsKept) {
  TempDir dir;
  const fs::path exams = dir / "exams";
  const fs::path a = makeStagingFolder(exams, "E1");
  const fs::path b = makeStagingFolder(exams, "E2");
  EXPECT_NE(a, b);
  writeFile(a / "half.stl", "x");
  fs::create_directories(exams / "E3");
  EXPECT_EQ(removeStagingLeftovers(exams), 2);
  EXPECT_FALSE(fs::exists(a));
  EXPECT_TRUE(fs::exists(exams / "E3"));
  EXPECT_EQ(removeStagingLeftovers(dir / "absent"), 0);
}

}  // namespace divitor::render
