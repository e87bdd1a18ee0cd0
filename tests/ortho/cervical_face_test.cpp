#include "core/ortho/cervical_face.h"

#include <gtest/gtest.h>

#include <cmath>

namespace divitor::ortho {
namespace {

// A 4x4-pixel column (the tooth, labelled on slices 3..9) standing on a base that fills
// every slice below its face, in air -1000, plaster 1400 (iso 200); voxels box-averaged
// in z. The face lies at faceSlice (a fractional slice index: 2.1 puts 0.6 of slice 2 in
// the base), sloping by `slope` slices per pixel along i.
struct ColumnOnBase {
  Volume volume;
  ToothLabels labels;
  ToothRegion tooth;
  static constexpr double kAir = -1000, kPlaster = 1400, kIso = 200;

  // i0: the column's first pixel along i (0: at the image border).
  explicit ColumnOnBase(double faceSlice = 2.1, double slope = 0, int i0 = 8) {
    volume.size = {20, 20, 10};
    volume.spacing = {0.4, 0.4, 0.4};
    volume.hu.assign(volume.voxelCount(), 0);
    labels.firstSlice = 0;
    labels.lastSlice = 9;
    labels.columns = 20;
    labels.rows = 20;
    labels.labels.assign(volume.voxelCount(), 0);
    tooth = {21, 3, 9, -1, i0, i0 + 4, 8, 12, 0, false};
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i) {
          const double face = faceSlice + slope * (i - 9.5);
          const double baseShare = std::clamp(face - (k - 0.5), 0.0, 1.0);
          const bool inColumn = i >= i0 && i < i0 + 4 && j >= 8 && j < 12;
          const double share = inColumn ? 1.0 : baseShare;
          volume.hu[volume.index(i, j, k)] = static_cast<int16_t>(std::lround(kAir + share * (kPlaster - kAir)));
          if (inColumn && k >= 3) {
            labels.labels[volume.index(i, j, k)] = 1;
            ++tooth.voxels;
          }
        }
    labels.teeth = {tooth};
  }
};

TEST(CervicalFace, TheCrownKeepsItsShareOfTheFaceSlice) {
  const ColumnOnBase c;
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, +1, ColumnOnBase::kIso);
  EXPECT_NEAR(face.air, ColumnOnBase::kAir, 1);
  EXPECT_NEAR(face.plaster, ColumnOnBase::kPlaster, 1);
  EXPECT_NEAR(face.gumSlice, 2.1, 0.01);
  // Slice 2: 0.6 of the voxel is base, so the crown, cut at the face, holds 0.4 of it.
  EXPECT_NEAR(face.crownLevel(2), ColumnOnBase::kAir + 0.4 * 2400, 5);
  // Slice 3 has no base beside the tooth: the crown keeps all of it.
  EXPECT_NEAR(face.crownLevel(3), ColumnOnBase::kPlaster, 2);
  // Slice 1 is base all round: nothing of the crown.
  EXPECT_NEAR(face.crownLevel(1), ColumnOnBase::kAir, 2);
}

TEST(CervicalFace, ASlopingFaceIsReadAtTheToothNotWhereTheRingIsFullest) {
  // The face rises 0.08 slice per pixel (2.3° at 0.4 mm voxels) and a neighbour's labels
  // take the ring's low side: a median over what is left reads the face 0.28 slice high.
  ColumnOnBase c(2.1, 0.08);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 7; ++i) c.labels.labels[c.volume.index(i, j, k)] = 2;
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, +1, ColumnOnBase::kIso);
  EXPECT_NEAR(face.gumSlice, 2.1, 0.02);
}

TEST(CervicalFace, CrownsPointingDownCountFromTheOtherSide) {
  // The same cast upside down: the base fills every slice above the face.
  ColumnOnBase c;
  const ColumnOnBase up;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) {
        c.volume.hu[c.volume.index(i, j, k)] = up.volume.hu[up.volume.index(i, j, 9 - k)];
        c.labels.labels[c.volume.index(i, j, k)] = up.labels.labels[up.volume.index(i, j, 9 - k)];
      }
  c.tooth.firstSlice = 0;
  c.tooth.lastSlice = 6;
  c.labels.teeth = {c.tooth};
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, -1, ColumnOnBase::kIso);
  EXPECT_NEAR(face.gumSlice, 9 - 2.1, 0.01);
  EXPECT_NEAR(face.crownLevel(7), ColumnOnBase::kAir + 0.4 * 2400, 5);
}

// A tooth at the image border has its ring on three sides only: the plane still fits.
TEST(CervicalFace, AToothAtTheImageBorderIsReadFromTheRingItHas) {
  const ColumnOnBase c(2.1, 0, 0);
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, +1, ColumnOnBase::kIso);
  EXPECT_NEAR(face.gumSlice, 2.1, 0.01);
}

// Neighbours' labels all round leave no base column beside the tooth: the cut falls back to
// the boundary of the last crown slice instead of reading an empty ring.
TEST(CervicalFace, NoBaseBesideTheToothFallsBackToItsLastCrownSlice) {
  ColumnOnBase c;
  for (size_t v = 0; v < c.labels.labels.size(); ++v)
    if (c.labels.labels[v] == 0) c.labels.labels[v] = 2;
  const CervicalFace face = cervicalFace(c.volume, c.labels, c.tooth, +1, ColumnOnBase::kIso);
  EXPECT_DOUBLE_EQ(face.gumSlice, 2.5);
  EXPECT_LT(face.air, ColumnOnBase::kIso);
  EXPECT_GT(face.plaster, ColumnOnBase::kIso);
}

}  // namespace
}  // namespace divitor::ortho
