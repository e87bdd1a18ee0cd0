#include "core/render/arch_volumes.h"

#include <gtest/gtest.h>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::render {

TEST(ArchVolumes, SliceRangeKeepsPatientPositions) {
  Volume v;
  v.size = {3, 2, 5};
  v.spacing = {0.5, 0.5, 2.0};
  v.origin = {10, 20, 30};
  v.axes = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, normalized(Vec3{0, 0.1, 1})};
  v.hu.resize(v.voxelCount());
  for (size_t i = 0; i < v.hu.size(); ++i) v.hu[i] = static_cast<int16_t>(i);
  const Volume part = sliceRange(v, 2, 3);
  EXPECT_EQ(part.size, (std::array<int, 3>{3, 2, 2}));
  const Vec3 a = part.toPatient(1, 1, 1), b = v.toPatient(1, 1, 3);
  EXPECT_NEAR(norm(a - b), 0, 1e-12);
  EXPECT_EQ(part.at(2, 1, 0), v.at(2, 1, 2));
  EXPECT_EQ(part.at(0, 0, 1), v.at(0, 0, 3));
}

TEST(ArchVolumes, MissingSeriesFolderIsBadInputNamingIt) {
  testing::TempDir dir;
  batch::RenderBatch b;
  b.examCode = "E1";
  batch::BatchSeries s;
  s.role = batch::Arch::Maxillary;
  s.seriesUid = "1.2.3";
  s.studyUid = "1.2";
  s.directory = "dicom/1.2/1.2.3";
  b.series.push_back(s);
  try {
    loadArchVolumes(b, dir.path(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dicom/1.2/1.2.3"), std::string::npos) << e.what();
  }
}

}  // namespace divitor::render
