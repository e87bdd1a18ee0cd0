// The face estimate from the grey values: a flat face between two slices of a box
// partial-volume phantom is found where it is, in either direction.
#include "core/surface/face_offset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace divitor::surface {
namespace {

constexpr double kAir = -1000, kPlaster = 1800, kIso = 399.5;

// 16×16×6 voxels of 0.5×0.5×0.4 mm; plaster where z < face (materialBelow) or z > face,
// each voxel holding the plaster fraction of its slab along z (its cube's partial volume).
Volume flatFace(double face, bool materialBelow) {
  Volume v;
  v.size = {16, 16, 6};
  v.spacing = {0.5, 0.5, 0.4};
  v.hu.resize(v.voxelCount());
  for (int k = 0; k < 6; ++k) {
    const double z = k * v.spacing.z, lo = z - v.spacing.z / 2;
    const double below = std::clamp((face - lo) / v.spacing.z, 0.0, 1.0);
    const double f = materialBelow ? below : 1 - below;
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) v.hu[v.index(i, j, k)] = static_cast<int16_t>(std::lround(kAir + f * (kPlaster - kAir)));
  }
  return v;
}

const std::vector<Vec2> kSquare{{1, 1}, {6, 1}, {6, 6}, {1, 6}};

TEST(FaceOffset, FindsAFlatFaceAboveTheLastLayerOfMaterial) {
  // Faces from just above slice 2 (z 0.8) to almost slice 3 (z 1.2): slice 3 holds up to
  // half of its cube, so it stays air and slice 2 is the last layer.
  for (const double face : {0.83, 0.9, 1.0, 1.05, 1.15}) {
    const Volume v = flatFace(face, true);
    const double h = faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 0.8, +1).offset;
    EXPECT_NEAR(0.8 + h, face, 2e-3) << "face at " << face;
  }
}

TEST(FaceOffset, FindsAFlatFaceBelowTheFirstLayerOfMaterial) {
  for (const double face : {0.45, 0.5, 0.62, 0.7}) {
    const Volume v = flatFace(face, false);  // material above the face: slice 2 (z 0.8) first
    const double h = faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 0.8, -1).offset;
    EXPECT_NEAR(0.8 - h, face, 2e-3) << "face at " << face;
  }
}

TEST(FaceOffset, BeyondTheVolumeCountsAsAir) {
  const Volume v = flatFace(10, true);  // every slice full: slice 5 (z 2.0) is the last
  EXPECT_NEAR(faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 2.0, +1).offset, 0.5 * v.spacing.z, 1e-3);
}

TEST(FaceOffset, NoColumnEndingThereGivesZero) {
  const Volume v = flatFace(1.0, true);
  // Slice 1 is full and so is slice 2 above it: the face does not lie between them.
  EXPECT_EQ(faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 0.4, +1).offset, 0.0);
  // A region outside the volume.
  const std::vector<Vec2> away{{100, 100}, {101, 100}, {101, 101}};
  EXPECT_EQ(faceEstimate(v, {kAir, kPlaster, kIso}, {&away}, 0.8, +1).offset, 0.0);
}

TEST(FaceOffset, AFaceOnTheLayerIsKeptOffIt) {
  const Volume v = flatFace(0.8001, true);
  const double h = faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 0.8, +1).offset;
  EXPECT_NEAR(h, 0.05 * v.spacing.z, 1e-9);  // clamped: a wall of zero height would be degenerate
}

// A paraboloid dome, apex at z = top, 0.25 mm lower at 2 mm from its axis (at (4, 4)),
// each voxel holding its column's plaster fraction along z.
Volume dome(double top) {
  Volume v;
  v.size = {16, 16, 6};
  v.spacing = {0.5, 0.5, 0.4};
  v.hu.resize(v.voxelCount());
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const double r2 = (i * 0.5 - 4) * (i * 0.5 - 4) + (j * 0.5 - 4) * (j * 0.5 - 4);
        const double surface = top - 0.0625 * r2, lo = k * v.spacing.z - v.spacing.z / 2;
        const double f = std::clamp((surface - lo) / v.spacing.z, 0.0, 1.0);
        v.hu[v.index(i, j, k)] = static_cast<int16_t>(std::lround(kAir + f * (kPlaster - kAir)));
      }
  return v;
}

TEST(FaceOffset, FindsTheSummitOfADome) {
  const Volume v = dome(1.14);  // 0.34 mm above slice 2 (z 0.8)
  const std::vector<Vec2> around{{2.5, 2.5}, {5.5, 2.5}, {5.5, 5.5}, {2.5, 5.5}};
  const FaceEstimate f = faceEstimate(v, {kAir, kPlaster, kIso}, {&around}, 0.8, +1);
  ASSERT_TRUE(f.summit);
  EXPECT_NEAR(f.summit->x, 4, 1e-9);
  EXPECT_NEAR(f.summit->y, 4, 1e-9);
  EXPECT_NEAR(f.summitOffset, 0.34, 0.01);
  EXPECT_LT(f.offset, f.summitOffset - 0.1 * v.spacing.z);
}

TEST(FaceOffset, APlateauHasNoSummit) {
  const Volume v = flatFace(1.0, true);
  const FaceEstimate f = faceEstimate(v, {kAir, kPlaster, kIso}, {&kSquare}, 0.8, +1);
  EXPECT_NEAR(f.offset, 0.2, 1e-3);
  EXPECT_FALSE(f.summit);
}

}  // namespace
}  // namespace divitor::surface
