#include "core/ortho/tooth_separation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace divitor::ortho {
namespace {

constexpr double kAir = -1000, kPlaster = 1400;

// Two upright round crowns (radius 2.1 mm, 4 mm apart: they interpenetrate by 0.2 mm as
// plaster crowns in contact do) meeting at x = 5 mm, voxelised with a box
// partial-volume model (4×4 samples per pixel), 0.2 mm pixels on 5 slices. The labels
// split the plaster where the floods met: `boundary` mm, off the contact.
struct TouchingCrowns {
  Volume volume;
  ToothLabels labels;

  explicit TouchingCrowns(double boundary, double secondCentreY = 2.4) {
    volume.size = {50, 24, 5};
    volume.spacing = {0.2, 0.2, 0.4};
    volume.hu.assign(volume.voxelCount(), 0);
    labels.firstSlice = 0;
    labels.lastSlice = 4;
    labels.columns = 50;
    labels.rows = 24;
    labels.labels.assign(volume.voxelCount(), 0);
    labels.teeth.resize(2);
    for (size_t t = 0; t < 2; ++t) labels.teeth[t] = {11 + static_cast<int>(t), 0, 4, -1, 50, 0, 24, 0, 0, false};
    const double cx[2] = {3.0, 7.0}, cy[2] = {2.4, secondCentreY};
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 50; ++i) {
        double share = 0;
        for (int sj = 0; sj < 4; ++sj)
          for (int si = 0; si < 4; ++si) {
            const double x = (i - 0.375 + si * 0.25) * 0.2, y = (j - 0.375 + sj * 0.25) * 0.2;
            bool in = false;
            for (int t = 0; t < 2; ++t) in = in || std::hypot(x - cx[t], y - cy[t]) <= 2.1;
            share += in ? 1.0 / 16 : 0;
          }
        for (int k = 0; k < 5; ++k) {
          volume.hu[volume.index(i, j, k)] = static_cast<int16_t>(std::lround(kAir + share * (kPlaster - kAir)));
          if (share < 0.5) continue;
          const size_t t = i * 0.2 < boundary ? 0 : 1;
          labels.labels[volume.index(i, j, k)] = static_cast<uint8_t>(t + 1);
          ToothRegion& r = labels.teeth[t];
          r.i0 = std::min(r.i0, i);
          r.i1 = std::max(r.i1, i + 1);
          r.j0 = std::min(r.j0, j);
          r.j1 = std::max(r.j1, j + 1);
          ++r.voxels;
        }
      }
  }
};

TEST(ToothSeparation, CutsAtTheContactWhereverTheFloodsMet) {
  for (double boundary : {4.6, 5.0, 5.4}) {
    SCOPED_TRACE("label boundary at x = " + std::to_string(boundary));
    const TouchingCrowns c(boundary);
    const auto all = toothSeparations(c.labels, c.volume, {kAir, kPlaster}, {0, 0, 1});
    ASSERT_EQ(all.size(), 2u);
    const auto& cuts = all[0];
    ASSERT_EQ(cuts.size(), 1u);
    EXPECT_EQ(cuts[0].neighbour, 1u);
    EXPECT_GT(dot(cuts[0].normal, Vec3{-1, 0, 0}), 0.9999);  // into tooth 0, along the centre line
    EXPECT_NEAR(cuts[0].point.x, 5.0, 0.05);
    const auto& other = all[1];
    ASSERT_EQ(other.size(), 1u);
    EXPECT_EQ(other[0].neighbour, 0u);
    EXPECT_LT(dot(other[0].normal, cuts[0].normal), -0.9999);  // the same plane, facing the other tooth
    EXPECT_NEAR(norm(other[0].point - cuts[0].point), 0, 1e-9);
  }
}

TEST(ToothSeparation, SquareToTheLineBetweenTheCrowns) {
  // The second crown 0.8 mm further along y: the contact normal turns by atan(0.8 / 4.08).
  const TouchingCrowns c(5.2, 3.2);
  const auto cuts = toothSeparations(c.labels, c.volume, {kAir, kPlaster}, {0, 0, 1})[0];
  ASSERT_EQ(cuts.size(), 1u);
  const Vec3 truth = normalized(Vec3{-4.0, -0.8, 0});  // centre to centre
  // Within 3°: the label centroids carry the flood boundary's error.
  EXPECT_GT(dot(cuts[0].normal, truth), std::cos(3 * M_PI / 180)) << cuts[0].normal.x << " " << cuts[0].normal.y;
}

TEST(ToothSeparation, NoPlaneForAToothWithoutNeighbours) {
  TouchingCrowns c(5.0);
  for (auto& l : c.labels.labels)
    if (l == 2) l = 0;
  const auto all = toothSeparations(c.labels, c.volume, {kAir, kPlaster}, {0, 0, 1});
  EXPECT_TRUE(all[0].empty());
  EXPECT_TRUE(all[1].empty());
}

}  // namespace
}  // namespace divitor::ortho
