#include "core/ortho/cervical_face.h"

#include <gtest/gtest.h>

#include <cmath>

namespace divitor::ortho {
namespace {

// A 4x4-pixel column (the tooth, labelled on slices 3..9) standing on a base that fills
// every slice below z = faceZ, in air -1000, plaster 1400 (iso 200); voxels box-averaged
// in z, so slice 2 holds the base's face.
struct ColumnOnBase {
  Volume volume;
  ToothLabels labels;
  ToothRegion tooth;
  static constexpr double kAir = -1000, kPlaster = 1400, kIso = 200, kFaceZ = 2.1 * 0.4;  // mm: 0.6 of slice 2 is base

  ColumnOnBase() {
    volume.size = {20, 20, 10};
    volume.spacing = {0.4, 0.4, 0.4};
    volume.hu.assign(volume.voxelCount(), 0);
    labels.firstSlice = 0;
    labels.lastSlice = 9;
    labels.columns = 20;
    labels.rows = 20;
    labels.labels.assign(volume.voxelCount(), 0);
    tooth = {21, 3, 9, -1, 8, 12, 8, 12, 0, false};
    for (int k = 0; k < 10; ++k) {
      const double lo = (k - 0.5) * 0.4, hi = (k + 0.5) * 0.4;
      const double baseShare = std::clamp((kFaceZ - lo) / (hi - lo), 0.0, 1.0);
      for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i) {
          const bool inColumn = i >= 8 && i < 12 && j >= 8 && j < 12;
          const double share = inColumn ? 1.0 : baseShare;
          volume.hu[volume.index(i, j, k)] = static_cast<int16_t>(std::lround(kAir + share * (kPlaster - kAir)));
          if (inColumn && k >= 3) {
            labels.labels[volume.index(i, j, k)] = 1;
            ++tooth.voxels;
          }
        }
    }
    labels.teeth = {tooth};
  }
};

TEST(CervicalFace, TheCrownKeepsItsShareOfTheFaceSlice) {
  const ColumnOnBase c;
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, 9, ColumnOnBase::kIso);
  EXPECT_NEAR(face.air, ColumnOnBase::kAir, 1);
  EXPECT_NEAR(face.plaster, ColumnOnBase::kPlaster, 1);
  // Slice 2: 0.6 of the voxel is base, so the crown, cut at the face, holds 0.4 of it.
  EXPECT_NEAR(face.crownLevel(c.volume, c.labels, c.tooth, 2, 3), ColumnOnBase::kAir + 0.4 * 2400, 2);
  // Slice 3 has no base beside the tooth: the crown keeps all of it.
  EXPECT_NEAR(face.crownLevel(c.volume, c.labels, c.tooth, 3, 3), ColumnOnBase::kPlaster, 2);
  // Slice 1 is base all round: nothing of the crown.
  EXPECT_NEAR(face.crownLevel(c.volume, c.labels, c.tooth, 1, 3), ColumnOnBase::kAir, 2);
}

}  // namespace
}  // namespace divitor::ortho
