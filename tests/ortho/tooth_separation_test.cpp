#include "core/ortho/tooth_separation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace divitor::ortho {
namespace {

// Two teeth side by side on 5 slices, split along the line i = 9.6 + 0.3·j (index units):
// the labels follow it in steps of a whole pixel.
struct SplitLabels {
  Volume volume;
  ToothLabels labels;
  static double boundary(int j) { return 9.6 + 0.3 * j; }

  SplitLabels() {
    volume.size = {24, 12, 5};
    volume.spacing = {0.4, 0.4, 0.5};
    volume.hu.assign(volume.voxelCount(), 1800);
    labels.firstSlice = 0;
    labels.lastSlice = 4;
    labels.columns = 24;
    labels.rows = 12;
    labels.labels.assign(volume.voxelCount(), 0);
    labels.teeth.resize(2);
    for (size_t t = 0; t < 2; ++t) {
      labels.teeth[t].fdi = 11 + static_cast<int>(t);
      labels.teeth[t].firstSlice = 0;
      labels.teeth[t].lastSlice = 4;
      labels.teeth[t].i0 = 24;
      labels.teeth[t].i1 = 0;
      labels.teeth[t].j0 = 1;
      labels.teeth[t].j1 = 11;
    }
    for (int k = 0; k < 5; ++k)
      for (int j = 1; j < 11; ++j)
        for (int i = 2; i < 22; ++i) {
          const size_t t = i < boundary(j) ? 0 : 1;
          labels.labels[volume.index(i, j, k)] = static_cast<uint8_t>(t + 1);
          ToothRegion& r = labels.teeth[t];
          r.i0 = std::min(r.i0, i);
          r.i1 = std::max(r.i1, i + 1);
          ++r.voxels;
        }
  }
};

TEST(ToothSeparation, FitsThePlaneBetweenTheStepsOfTheLabels) {
  const SplitLabels s;
  const auto cuts = toothSeparations(s.labels, s.volume, 0);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_EQ(cuts[0].neighbour, 1u);
  // The true plane in grid mm: x = 0.4·(9.6 + 0.3·y/0.4) → normal ∝ (1, −0.3, 0), pointing
  // into tooth 0 (towards −x).
  const Vec3 truth = normalized(Vec3{-1, 0.3, 0});
  EXPECT_GT(dot(cuts[0].normal, truth), std::cos(3 * M_PI / 180)) << cuts[0].normal.x << " " << cuts[0].normal.y;
  // On the plane to a fifth of a pixel (the labels alone are up to half a pixel off).
  for (int j = 1; j < 11; ++j) {
    const Vec3 onTruth = gridMm(s.volume, SplitLabels::boundary(j), j, 2);
    EXPECT_NEAR(dot(onTruth - cuts[0].point, cuts[0].normal), 0, 0.2 * 0.4) << "row " << j;
  }
  const auto other = toothSeparations(s.labels, s.volume, 1);
  ASSERT_EQ(other.size(), 1u);
  EXPECT_LT(dot(other[0].normal, cuts[0].normal), -0.999);  // the same plane, facing the other tooth
}

TEST(ToothSeparation, NoPlaneForAToothWithoutNeighbours) {
  SplitLabels s;
  for (auto& l : s.labels.labels)
    if (l == 2) l = 0;
  EXPECT_TRUE(toothSeparations(s.labels, s.volume, 0).empty());
}

}  // namespace
}  // namespace divitor::ortho
