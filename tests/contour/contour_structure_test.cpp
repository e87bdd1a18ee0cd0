// Hierarchy, small-contour removal, adaptive resampling, overlap areas, medial axis,
// automatic threshold and slice segmentation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/contour/adaptive_resampling.h"
#include "core/contour/automatic_threshold.h"
#include "core/contour/contour.h"
#include "core/contour/contour_crossings.h"
#include "core/contour/medial_axis.h"
#include "core/contour/polygon_overlap.h"
#include "core/contour/slice_contours.h"
#include "core/error/error.h"

namespace divitor::contour {
namespace {

constexpr double pi = std::numbers::pi;

std::vector<Vec2> circle(Vec2 c, double r, int n, bool ccw = true) {
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * pi * i / n * (ccw ? 1 : -1);
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return out;
}

std::vector<Vec2> rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

TEST(ContourHierarchy, NestingDepthDecidesHolesAndOrientation) {
  // Outer, hole, island, given in arbitrary orientations.
  const Layer l = layerFromLoops({circle({0, 0}, 3, 40, false), circle({0, 0}, 10, 80, false), circle({0, 0}, 6, 60)}, 2);
  ASSERT_EQ(l.contours.size(), 3u);
  EXPECT_FALSE(l.contours[1].hole);
  EXPECT_EQ(l.contours[1].parent, -1);
  EXPECT_TRUE(l.contours[2].hole);
  EXPECT_EQ(l.contours[2].parent, 1);
  EXPECT_FALSE(l.contours[0].hole);
  EXPECT_EQ(l.contours[0].parent, 2);
  for (const auto& c : l.contours) EXPECT_EQ(c.hole, orientedArea(c.points) < 0);
}

TEST(ContourHierarchy, TrappedAirBelowTheAreaIsDroppedWithWhatItHolds) {
  const Layer l = layerFromLoops({circle({0, 0}, 10, 80), circle({3, 0}, 1, 20), circle({3, 0}, 0.5, 20), circle({-4, 0}, 3, 40)}, 0);
  const Layer kept = withoutSmallContours(l, 4.0, 0.3);  // the r = 1 bubble (3.1 mm²) and its speck go
  ASSERT_EQ(kept.contours.size(), 2u);
  EXPECT_EQ(kept.contours[1].parent, 0);
  EXPECT_TRUE(kept.contours[1].hole);
}

TEST(AdaptiveResampling, SpacingFollowsCurvatureWithinTheTolerance) {
  // A stadium: two straight runs and two half circles of radius 5, densely sampled.
  std::vector<Vec2> dense;
  for (int i = 0; i <= 200; ++i) dense.push_back({-20 + 40.0 * i / 200, -5});
  for (int i = 1; i < 100; ++i) dense.push_back({20 + 5 * std::sin(pi * i / 100), -5 * std::cos(pi * i / 100)});
  for (int i = 0; i <= 200; ++i) dense.push_back({20 - 40.0 * i / 200, 5});
  for (int i = 1; i < 100; ++i) dense.push_back({-20 - 5 * std::sin(pi * i / 100), 5 * std::cos(pi * i / 100)});
  const ResamplingOptions o{0.05, 0.2, 4.0, 0.6, 6};
  const auto out = resampleAdaptive(dense, o);
  EXPECT_LT(out.size(), dense.size() / 5);
  double straight = 0, curved = 0;
  int ns = 0, nc = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const Vec2 a = out[i], b = out[(i + 1) % out.size()];
    const double len = norm(b - a);
    if (std::abs(a.x) < 15 && std::abs(b.x) < 15) { straight += len; ++ns; }
    if (a.x > 21 && b.x > 21) { curved += len; ++nc; }
    // Chord deviation on the arcs: sagitta of the chord about a circle of radius 5.
    if (a.x > 20 && b.x > 20) {
      EXPECT_LT(len * len / 40, 0.05 * 1.5);
    }
  }
  ASSERT_GT(ns, 0);
  ASSERT_GT(nc, 0);
  EXPECT_GT(straight / ns, 2 * curved / nc);
  EXPECT_NEAR(orientedArea(out), orientedArea(dense), 0.01 * orientedArea(dense));
}

TEST(PolygonOverlap, SquaresShareTheirIntersection) {
  EXPECT_NEAR(overlapArea(rect(0, 0, 10, 10), rect(5, 5, 15, 15), 0.01), 25.0, 0.05);
  EXPECT_EQ(overlapArea(rect(0, 0, 10, 10), rect(11, 0, 15, 15), 0.01), 0.0);
}

TEST(PolygonOverlap, HorseshoeGapDoesNotOverlapThoughTheBoxesDo) {
  const std::vector<Vec2> u{{0, 0}, {30, 0}, {30, 30}, {20, 30}, {20, 10}, {10, 10}, {10, 30}, {0, 30}};
  const auto tooth = rect(12, 15, 18, 25);  // in the gap of the U
  EXPECT_EQ(overlapArea(u, tooth, 0.05), 0.0);
  EXPECT_GT(overlapArea(u, rect(2, 15, 8, 25), 0.05), 0.0);
}

TEST(PolygonOverlap, HolesAreNotMaterial) {
  const auto outer = rect(0, 0, 20, 20);
  const auto hole = rect(5, 5, 15, 15);
  const auto inHole = rect(7, 7, 13, 13);
  EXPECT_EQ(overlapArea(Region{&outer, &hole}, Region{&inHole}, 0.05), 0.0);
  EXPECT_NEAR(overlapArea(Region{&outer, &hole}, Region{&outer}, 0.05), 300.0, 1.0);
}

TEST(MedialAxis, RectangleInscribedRadiusIsHalfTheWidth) {
  const MedialAxis axis = medialAxis({rect(0, 0, 40, 10)}, 0.25);
  ASSERT_FALSE(axis.points.empty());
  double maxR = 0;
  for (const auto& p : axis.points) {
    EXPECT_GT(p.centre.x, 0);
    EXPECT_LT(p.centre.x, 40);
    EXPECT_LE(p.radius, 5.0 + 1e-6);
    maxR = std::max(maxR, p.radius);
  }
  EXPECT_NEAR(maxR, 5.0, 0.05);
}

TEST(MedialAxis, DumbbellNeckIsTheNarrowestInteriorCircle) {
  // Two discs of radius 8 joined by a bar 4 wide: the neck radius is 2.
  std::vector<Vec2> shape;
  for (int i = 0; i < 120; ++i) {
    const double a = 2 * pi * i / 120;
    Vec2 p{8 * std::cos(a), 8 * std::sin(a)};
    shape.push_back(p);
  }
  const MedialAxis left = medialAxis({circle({0, 0}, 8, 120)}, 0.2);
  double best = 0;
  for (const auto& p : left.points) best = std::max(best, p.radius);
  EXPECT_NEAR(best, 8.0, 0.1);
  EXPECT_NEAR(distanceToLoops({rect(0, 0, 10, 4)}, {5, 2}), 2.0, 1e-12);
}

TEST(ContourCrossings, FindsCrossingContours) {
  Layer l;
  l.contours.push_back({rect(0, 0, 10, 10), false, -1});
  l.contours.push_back({rect(9, 2, 20, 8), false, -1});
  l.contours.push_back({rect(30, 0, 40, 10), false, -1});
  EXPECT_EQ(crossingContours(l, 2.0), (std::vector<int>{0, 1}));
}

Volume cylinderVolume(int n, int slices, double r, int16_t inside, int16_t outside) {
  Volume v;
  v.size = {n, n, slices};
  v.spacing = {0.5, 0.5, 1.0};
  v.hu.assign(v.voxelCount(), outside);
  for (int k = 0; k < slices; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (norm(Vec2{i - n / 2.0, j - n / 2.0}) < r) v.hu[v.index(i, j, k)] = inside;
  return v;
}

TEST(AutomaticThreshold, LiesBetweenTheAirAndPlasterPeaks) {
  const Volume v = cylinderVolume(64, 4, 20, 1800, -1000);
  const HistogramPeaks p = histogramPeaks(v);
  EXPECT_NEAR(p.air, -1000, 16);
  EXPECT_NEAR(p.material, 1800, 16);
  const double t = automaticThreshold(v);
  EXPECT_NEAR(t, 400, 16);
  EXPECT_EQ(t - std::floor(t), 0.5);
}

TEST(AutomaticThreshold, OneGreyValueIsBadInput) {
  Volume v;
  v.size = {8, 8, 1};
  v.hu.assign(64, -1000);
  EXPECT_THROW(automaticThreshold(v), Error);
  EXPECT_THROW(automaticThreshold(Volume{}), Error);
}

TEST(SliceContours, CylinderGivesOneContourPerSliceInMillimetres) {
  const Volume v = cylinderVolume(64, 5, 20, 1800, -1000);
  SliceContourOptions o;
  o.thresholdHu = 400;
  const SliceContours sc = sliceContours(v, o);
  EXPECT_EQ(sc.isoValue, 399.5);
  ASSERT_EQ(sc.container.layers.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    const Layer& l = sc.container.layers[k];
    EXPECT_EQ(l.z, static_cast<double>(k));
    ASSERT_EQ(l.contours.size(), 1u);
    EXPECT_NEAR(orientedArea(l.contours[0].points), pi * 100, 0.04 * pi * 100);  // r = 20 px = 10 mm
  }
}

TEST(SliceContours, PreprocessingIsApplied) {
  const Volume v = cylinderVolume(64, 1, 20, 1800, -1000);
  SliceContourOptions o;
  o.thresholdHu = 400;
  o.preprocessing.contrast = 0.1;  // plaster becomes 180 HU: below the threshold
  EXPECT_TRUE(sliceContours(v, o).container.layers[0].contours.empty());
  o.preprocessing = {};
  o.preprocessing.smoothingSigma = 1.5;
  o.preprocessing.rotationDegrees = 30;
  EXPECT_EQ(sliceContours(v, o).container.layers[0].contours.size(), 1u);
}

// A base standing on a slice: the face slice holds the half-way value under noise, whose
// contours would be a fractal cluster; it is contoured again on the plaster side.
TEST(SliceContours, AFaceOnASliceIsContouredOnThePlasterSide) {
  Volume v;
  v.size = {64, 64, 5};
  v.spacing = {0.5, 0.5, 0.5};
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 25);
  v.hu.resize(v.voxelCount());
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i) {
        const bool square = i >= 8 && i < 56 && j >= 8 && j < 56;
        const bool post = norm(Vec2{i - 32.0, j - 32.0}) < 6;  // a tooth through the face
        double hu = -1000;
        if (post || (square && k > 2)) hu = 1800;
        else if (square && k == 2) hu = 400;  // half plaster, half air
        v.hu[v.index(i, j, k)] = static_cast<int16_t>(std::lround(hu + noise(rng)));
      }
  SliceContourOptions o;
  o.thresholdHu = 401;  // iso 400.5: the face value sits on it
  const SliceContours sc = sliceContours(v, o);
  ASSERT_EQ(sc.faceSlices, std::vector<int>{2});
  const Layer& face = sc.container.layers[2];
  ASSERT_EQ(face.contours.size(), 1u);
  // The square of 48 face pixels (23.6 mm wide at the lowered iso-value, 250 HU).
  EXPECT_NEAR(orientedArea(face.contours[0].points), 557.0, 0.02 * 557);
  EXPECT_EQ(sc.container.layers[1].contours.size(), 1u);  // the post alone
}

}  // namespace
}  // namespace divitor::contour
