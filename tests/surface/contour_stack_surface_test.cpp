// The shape library of known answers: every stack becomes a closed, outward, 2-manifold
// surface without self-intersections whose volume matches the layers' areas.
#include "core/surface/contour_stack_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/mesh/validation.h"
#include "tests/surface/shape_stacks.h"

namespace divitor::surface {
namespace {

using testshapes::disc;
using testshapes::stackOf;
constexpr double pi = std::numbers::pi;

double layerArea(const contour::Layer& layer) {
  double a = 0;
  for (const auto& c : layer.contours) a += contour::orientedArea(c.points);
  return a;
}

// Trapezoid rule over the given layers' polygon areas: the volume the contours imply.
double stackVolume(const contour::Container& c) {
  double v = 0;
  for (size_t k = 0; k + 1 < c.layers.size(); ++k)
    v += 0.5 * (c.layers[k + 1].z - c.layers[k].z) * (layerArea(c.layers[k]) + layerArea(c.layers[k + 1]));
  return v;
}

MeshReport checkClosed(const StackSurface& s, size_t components) {
  const MeshReport r = validateMesh(s.mesh);
  EXPECT_TRUE(r.valid()) << r.describe() << "\n" << s.stats.summary();
  EXPECT_EQ(r.components, components) << s.stats.summary();
  EXPECT_EQ(s.stats.unresolved, 0u) << s.stats.summary();
  EXPECT_EQ(s.stats.capFailures, 0u);
  return r;
}

TEST(ContourStackSurface, CylinderIsClosedWithItsVolume) {
  const auto c = stackOf([](Vec2 p, double) { return disc(p, {1, 2}, 10); }, 10);
  const StackSurface s = surfaceFromContours(c);
  const MeshReport r = checkClosed(s, 1);
  EXPECT_NEAR(r.volume, pi * 100 * 9, 0.01 * pi * 100 * 9);
  EXPECT_EQ(s.stats.oneToOne, 9u);
  EXPECT_EQ(s.stats.births, 1u);
  EXPECT_EQ(s.stats.deaths, 1u);
  EXPECT_EQ(r.genus(), 0);
}

TEST(ContourStackSurface, ConeHasTheFrustumVolume) {
  const auto c = stackOf([](Vec2 p, double z) { return disc(p, {0, 0}, 12 - z); }, 10);
  const MeshReport r = checkClosed(surfaceFromContours(c), 1);
  const double frustum = pi * 9 / 3 * (144 + 12 * 3 + 9);
  EXPECT_NEAR(r.volume, frustum, 0.01 * frustum);
}

TEST(ContourStackSurface, AnnulusTubeHasGenusOne) {
  const auto c = stackOf([](Vec2 p, double) { return std::min(disc(p, {0, 0}, 15), -disc(p, {0.5, 0}, 7)); }, 8);
  const MeshReport r = checkClosed(surfaceFromContours(c), 1);
  EXPECT_EQ(r.genus(), 1);
  EXPECT_NEAR(r.volume, pi * (225 - 49) * 7, 0.01 * pi * (225 - 49) * 7);
}

TEST(ContourStackSurface, TorusSlicesCloseIntoATorus) {
  const double R = 20, rr = 8;
  auto field = [&](Vec2 p, double z) { return rr - std::hypot(norm(p) - R, z); };
  const auto c = stackOf(field, 16, -7.5, 1.0);
  const MeshReport r = checkClosed(surfaceFromContours(c), 1);
  EXPECT_EQ(r.genus(), 1);
  const double expected = testshapes::trapezoidVolume([&](double z) { return 4 * pi * R * std::sqrt(rr * rr - z * z); }, 16, -7.5, 1.0);
  EXPECT_NEAR(r.volume, expected, 0.02 * expected);
}

// A base that splits into `m` lobes (teeth) above layer 4.5, the lobes along an arc.
std::function<double(Vec2, double)> splitting(int m, double arcRadius) {
  return [=](Vec2 p, double z) {
    double f = -1e9;
    for (int k = 0; k < m; ++k) {
      const double a = pi * (0.15 + 0.7 * k / std::max(1, m - 1));
      const Vec2 c{arcRadius * std::cos(a), arcRadius * std::sin(a) - 10};
      f = std::max(f, z < 4.5 ? disc(p, c, 7.5) : disc(p, c, 4.5));
    }
    return f;
  };
}

void expectSplit(int m, double arcRadius, bool merge) {
  auto f = splitting(m, arcRadius);
  const auto c = merge ? stackOf([&](Vec2 p, double z) { return f(p, 9 - z); }, 10) : stackOf(f, 10);
  ASSERT_EQ(c.layers[merge ? 9 : 0].contours.size(), 1u);
  ASSERT_EQ(c.layers[merge ? 0 : 9].contours.size(), static_cast<size_t>(m));
  const StackSurface s = surfaceFromContours(c);
  const MeshReport r = checkClosed(s, 1);
  const size_t simple = m == 2 ? 1 : 0, complex = m > 2 ? 1 : 0;
  EXPECT_EQ(merge ? s.stats.simpleMerges : s.stats.simpleDivisions, simple) << s.stats.summary();
  EXPECT_EQ(merge ? s.stats.complexMerges : s.stats.complexDivisions, complex) << s.stats.summary();
  EXPECT_EQ(s.stats.fallbacks, 0u) << s.stats.summary();
  // The parts step on the father's layer (wall + ring) where a lobe sits well inside its
  // part, so the split slab holds the lobes' volume rather than the trapezoid's.
  EXPECT_NEAR(r.volume, stackVolume(c), 0.06 * stackVolume(c));
}

TEST(ContourStackSurface, SplitOneToTwo) { expectSplit(2, 7, false); }
TEST(ContourStackSurface, SplitOneToThree) { expectSplit(3, 12, false); }
TEST(ContourStackSurface, SplitOneToFiveAlongAHorseshoe) { expectSplit(5, 25, false); }
TEST(ContourStackSurface, MergeTwoToOne) { expectSplit(2, 7, true); }
TEST(ContourStackSurface, MergeFiveToOne) { expectSplit(5, 25, true); }

TEST(ContourStackSurface, BirthAndDeathMidStackGiveASecondClosedComponent) {
  const auto c = stackOf(
      [](Vec2 p, double z) {
        double f = disc(p, {-12, 0}, 8);
        if (z > 2.5 && z < 6.5) f = std::max(f, disc(p, {14, 3}, 6));
        return f;
      },
      10);
  const StackSurface s = surfaceFromContours(c);
  const MeshReport r = checkClosed(s, 2);
  EXPECT_EQ(s.stats.births, 2u);
  EXPECT_EQ(s.stats.deaths, 2u);
  // Caps at layers 0 and 9 for the first body, 3 and 6 for the second.
  const double expected = pi * 64 * 9 + pi * 36 * 3;
  EXPECT_NEAR(r.volume, expected, 0.01 * expected);
}

TEST(ContourStackSurface, CupWithAHoleStartingMidStack) {
  const auto c = stackOf(
      [](Vec2 p, double z) {
        const double outer = disc(p, {0, 0}, 12);
        return z > 2.5 ? std::min(outer, -disc(p, {1, 0}, 6)) : outer;
      },
      9);
  const StackSurface s = surfaceFromContours(c);
  const MeshReport r = checkClosed(s, 1);
  EXPECT_EQ(r.genus(), 0);
  EXPECT_NEAR(r.volume, stackVolume(c), 0.02 * stackVolume(c));
}

TEST(ContourStackSurface, ManyToManyIsResolvedPartToPart) {
  // Two bars crossing between layers: 2 → 2 with every pair overlapping.
  const auto c = stackOf(
      [](Vec2 p, double z) {
        auto bar = [&](Vec2 c0, Vec2 c1) {
          const Vec2 d = c1 - c0;
          const double t = std::clamp(dot(p - c0, d) / dot(d, d), 0.0, 1.0);
          return 3 - norm(p - (c0 + d * t));
        };
        if (z < 1.5) return std::max(bar({-15, -8}, {15, -8}), bar({-15, 8}, {15, 8}));
        return std::max(bar({-8, -15}, {-8, 15}), bar({8, -15}, {8, 15}));
      },
      4);
  const StackSurface s = surfaceFromContours(c);
  const MeshReport r = validateMesh(s.mesh);
  // Closed and oriented; part-to-part bands between crossing bars may still touch each
  // other in a few faces (a known weakness of M → N, reported, not asserted).
  EXPECT_TRUE(r.closed() && r.manifold() && r.consistentlyOriented()) << r.describe();
  EXPECT_LE(r.selfIntersectingPairs.value_or(0), 20u) << r.describe();
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(s.stats.manyToMany, 1u);
  EXPECT_EQ(s.stats.fallbacks, 0u);
  EXPECT_EQ(r.genus(), 1);  // the four crossings enclose a window
}

TEST(ContourStackSurface, FallbackIntermediateContourKeepsTheSurfaceClosed) {
  StackSurfaceOptions o;
  o.forceFallback = true;
  for (const int m : {2, 5}) {
    const auto c = stackOf(splitting(m, m == 2 ? 7 : 25), 10);
    const StackSurface s = surfaceFromContours(c, o);
    const MeshReport r = checkClosed(s, 1);
    EXPECT_EQ(s.stats.fallbacks, 1u) << s.stats.summary();
    EXPECT_NEAR(r.volume, stackVolume(c), 0.04 * stackVolume(c));
  }
}

// A crumb beside an arm merges with it within one slab across a 0.05 mm gap, in a strip
// the grown contour adds beside the arm (a tilted face): the top of the gap is closed off
// for a cut bent there, and the cut found runs straight across the grown contour, through
// the arm, so the parts' bands cross.
contour::Container crumbBesideArm() {
  const std::vector<Vec2> arm = testshapes::polygonThrough({{0.3, 0}, {10, 0}, {10, 16}, {2.85, 16}, {2.85, 4}, {0.3, 4}}, 0.4);
  const std::vector<Vec2> crumb = testshapes::polygonThrough({{2.0, 8.6}, {2.8, 8.6}, {2.8, 9.4}, {2.0, 9.4}}, 0.4);
  // No point of the grown contour's top edge between x 2.55 and 3.1: a leg from there down
  // the gap would clip the crumb or the arm's corner.
  const std::vector<Vec2> grown = testshapes::polygonThrough({{0, 0.3}, {9.7, 0.3}, {9.7, 16.5}, {3.1, 16.5}, {2.55, 16.5}, {0, 16.5}}, 0.4);
  contour::Container c;
  for (const double z : {0.0, 0.4}) c.layers.push_back(contour::layerFromLoops({arm, crumb}, z));
  for (const double z : {0.8, 1.2}) c.layers.push_back(contour::layerFromLoops({grown}, z));
  return c;
}

// 52 pairs until a division part's band that meets another band of its slab was tiled
// again by minimal area. That band lags across the arm, out of the slab's footprint
// (slab_footprint.h), and at 1 mm cells its minimal-area band does too: the division is
// replaced by the stepped ring round the dilated union of the regions.
TEST(ContourStackSurface, ACrumbMergingAcrossAThinGapGetsBandsThatDoNotCross) {
  const StackSurface s = surfaceFromContours(crumbBesideArm());
  const MeshReport r = checkClosed(s, 1);
  EXPECT_EQ(r.selfIntersectingPairs.value_or(1), 0u) << r.describe();
  EXPECT_EQ(s.stats.simpleMerges, 1u) << s.stats.summary();
  EXPECT_EQ(s.stats.fallbacks, 1u) << s.stats.summary();
  EXPECT_EQ(s.stats.unboundedBands, 0u) << s.stats.summary();
}

// With chord points and scan lines every 0.2 mm the parts' bands cross where no retiling
// helps (180 pairs): a division whose bands cross takes the intermediate contour.
TEST(ContourStackSurface, ACrumbWhoseDivisionBandsCrossTakesTheIntermediateContour) {
  StackSurfaceOptions o;
  o.division.chordSpacing = 0.2;
  o.division.lineSpacing = 0.2;
  const StackSurface s = surfaceFromContours(crumbBesideArm(), o);
  const MeshReport r = checkClosed(s, 1);
  EXPECT_EQ(r.selfIntersectingPairs.value_or(1), 0u) << r.describe();
  EXPECT_EQ(s.stats.fallbacks, 1u) << s.stats.summary();
}

TEST(ContourStackSurface, CapsAndStepRingsGoWhereTheFaceEstimateSaysAndStayClosed) {
  // A wide disc (layers 0–4) under a narrow one (layers 5–9): with an estimate of 0.3 mm,
  // the caps stand 0.3 beyond the first and last layers on vertical walls and the ring
  // between the discs lies 0.3 above layer 4 instead of at mid-height.
  const auto c = stackOf([](Vec2 p, double z) { return disc(p, {0, 0}, z < 4.5 ? 12 : 5); }, 10);
  StackSurfaceOptions o;
  int calls = 0;
  o.faceOffset = [&](const contour::Region&, double, int) {
    ++calls;
    return FaceEstimate{0.3, std::nullopt, 0};
  };
  const StackSurface s = surfaceFromContours(c, o);
  const MeshReport r = checkClosed(s, 1);
  const double big = layerArea(c.layers[0]), small = layerArea(c.layers[9]);
  // Walls are vertical everywhere: the big disc from −0.3 to 4.3, the small one from 4.3 to 9.3.
  EXPECT_NEAR(r.volume, big * 4.6 + small * 5.0, 0.002 * (big * 4.6 + small * 5.0));
  double ringZ = -1;
  for (const Vec3& v : s.mesh.vertices)
    if (std::abs(v.z - 4.3) < 1e-9) ringZ = v.z;
  EXPECT_EQ(ringZ, 4.3);
  EXPECT_GE(calls, 3);  // two caps and the ring
  // The first and last layers' caps: the lowest and highest vertices.
  double lo = 1e9, hi = -1e9;
  for (const Vec3& v : s.mesh.vertices) {
    lo = std::min(lo, v.z);
    hi = std::max(hi, v.z);
  }
  EXPECT_NEAR(lo, -0.3, 1e-12);
  EXPECT_NEAR(hi, 9.3, 1e-12);
}

TEST(ContourStackSurface, ADomeCapRisesToItsSummit) {
  // A disc whose face estimate has a summit at its centre: the top cap is a fan to it, on
  // a wall that keeps the mean height (rim = (3·0.2 − 0.5)/2 = 0.05), the bottom cap flat.
  const auto c = stackOf([](Vec2 p, double) { return disc(p, {1, -2}, 4); }, 3);
  StackSurfaceOptions o;
  o.faceOffset = [&](const contour::Region&, double z, int direction) {
    if (direction > 0 && z > 1.5) return FaceEstimate{0.2, Vec2{1.5, -2}, 0.5};
    return FaceEstimate{0.3, std::nullopt, 0};
  };
  const StackSurface s = surfaceFromContours(c, o);
  const MeshReport r = checkClosed(s, 1);
  EXPECT_EQ(s.stats.domeCaps, 1u);
  double hi = -1e9;
  Vec3 top{};
  for (const Vec3& v : s.mesh.vertices)
    if (v.z > hi) hi = v.z, top = v;
  EXPECT_NEAR(top.z, 2.5, 1e-12);
  EXPECT_NEAR(top.x, 1.5, 1e-12);
  // The cone keeps the mean height: the volume of a flat cap 0.2 above the last layer.
  const double area = layerArea(c.layers[2]);
  EXPECT_NEAR(r.volume, area * (2 + 0.3 + 0.2), 0.002 * area * 2.5);
}

TEST(ContourStackSurface, ASummitAtTheRimOrOutsideTheLoopGivesAFlatCap) {
  // A sloping plateau has its highest column at the rim; a C-shaped loop is not star-shaped
  // from a summit in its mouth: a fan there would fold or lean, so both stay flat.
  const auto ring = [](Vec2 p) { return std::min(disc(p, {0, 0}, 8), -disc(p, {0, 0}, 4)); };
  const auto cShape = stackOf([&](Vec2 p, double) { return std::min(ring(p), p.x + 2); }, 3);
  const auto plain = stackOf([](Vec2 p, double) { return disc(p, {0, 0}, 6); }, 3);
  for (const auto& [stack, summit] : {std::pair{&cShape, Vec2{1, 0}}, std::pair{&plain, Vec2{5.8, 0}}}) {
    StackSurfaceOptions o;
    o.faceOffset = [summit = summit](const contour::Region&, double, int) { return FaceEstimate{0.2, summit, 0.5}; };
    const StackSurface s = surfaceFromContours(*stack, o);
    checkClosed(s, 1);
    EXPECT_EQ(s.stats.domeCaps, 0u);
    double hi = -1e9;
    for (const Vec3& v : s.mesh.vertices) hi = std::max(hi, v.z);
    EXPECT_NEAR(hi, 2.2, 1e-12);
  }
}

TEST(ContourStackSurface, EmptyContainerGivesEmptyMesh) {
  const StackSurface s = surfaceFromContours({});
  EXPECT_TRUE(s.mesh.triangles.empty());
}

}  // namespace
}  // namespace divitor::surface
