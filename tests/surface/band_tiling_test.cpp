// Bands that must not fold: the adaptive walk lagging behind a long pocket of the other
// contour, tiled again by the minimal-area band.
#include "core/surface/band_tiling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "core/mesh/self_intersections.h"
#include "core/surface/adaptive_triangulation.h"
#include "core/surface/optimal_tiling.h"
#include "tests/surface/shape_stacks.h"

namespace divitor::surface {
namespace {

std::vector<Vec2> circle(double r, int n, double from, double to, Vec2 c = {0, 0}) {
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) {
    const double a = from + (to - from) * i / n;
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return out;
}

// A disc whose boundary turns in at the right along a narrow slit that opens into a
// cavity near the centre: two crowns about to separate, counter-clockwise.
std::vector<Vec2> discWithSlitAndCavity() {
  const double r = 4.5, half = 0.25;
  const double mouth = std::asin(half / r);
  std::vector<Vec2> out = circle(r, 56, mouth, 2 * std::numbers::pi - mouth);
  for (double x = r * std::cos(mouth); x > 1.5; x -= 0.4) out.push_back({x, -half});  // lower wall, inwards
  const double open = std::asin(half / 1.0);
  for (const Vec2 v : circle(1.0, 16, -open, -2 * std::numbers::pi + open, {0.5, 0})) out.push_back(v);  // cavity, clockwise
  for (double x = 1.5 + 0.5; x < r * std::cos(mouth); x += 0.4) out.push_back({x, half});  // upper wall, outwards
  return out;
}

// A U 20 mm wide with arms 4 mm wide, the left one 10 mm tall and the right one 8 mm,
// counter-clockwise; the right arm reaches `longer` further up and `wider` further out.
std::vector<Vec2> uShape(double longer, double wider) {
  return testshapes::polygonThrough({{0, 0}, {20 + wider, 0}, {20 + wider, 8 + longer}, {16, 8 + longer}, {16, 4}, {4, 4}, {4, 10}, {0, 10}}, 0.8);
}

void expectBandInvariants(const std::vector<BandTriangle>& tris, int m, int n) {
  ASSERT_EQ(tris.size(), static_cast<size_t>(m + n));
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++uses[{t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]}];
  for (int i = 0; i < m; ++i) EXPECT_EQ((uses[{i, (i + 1) % m}]), 1) << "P edge " << i;
  for (int j = 0; j < n; ++j) EXPECT_EQ((uses[{m + (j + 1) % n, m + j}]), 1) << "Q edge " << j;
}

TEST(BandTiling, APocketLongerThanTheLookAheadIsTiledWithoutAFold) {
  const std::vector<Vec2> p = circle(5.0, 48, 0, 2 * std::numbers::pi);
  const std::vector<Vec2> q = discWithSlitAndCavity();
  // The premise: the walk lags at the slit's mouth and the adaptive band folds.
  EXPECT_TRUE(bandFolds(p, q, tileAdaptive(p, q)));
  BandFold fold = BandFold::None;
  const auto tris = tileBand(p, q, 1.0, &fold);
  EXPECT_EQ(fold, BandFold::Retiled);
  expectBandInvariants(tris, static_cast<int>(p.size()), static_cast<int>(q.size()));
  EXPECT_FALSE(bandFolds(p, q, tris));
}

// A tilted base: the slice sweeps across a face nearly parallel to it, and within one
// slab (0.4 mm) an arm of the upper contour reaches 6 mm further up and 3 mm further out.
// The walk waits at the foot of that extra wall while the lower contour runs round its
// arm's end, along the gap and up the other arm, and catches up only when the lower
// contour rises past it again: two long fans across the gap, no fold, more than three
// times the minimal area (the mandible at tilt-y -6°: 6 times, in a base band).
TEST(BandTiling, ABandLaggingRoundALongerArmIsTiledByMinimalArea) {
  const double height = 0.4;
  const std::vector<Vec2> p = uShape(0, 0), q = uShape(6, 3);
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  const auto adaptive = tileAdaptive(p, q);
  const double least = bandArea(p, 0, q, height, bandTriangles(optimalPath(p, 0, q, height), m, n));
  // The premise: the adaptive band does not fold but is several times the minimal area.
  EXPECT_FALSE(bandFolds(p, q, adaptive));
  EXPECT_GT(bandArea(p, 0, q, height, adaptive), 3.5 * least);
  BandFold fold = BandFold::None;
  const auto tris = tileBand(p, q, height, &fold);
  EXPECT_EQ(fold, BandFold::Retiled);
  expectBandInvariants(tris, m, n);
  EXPECT_FALSE(bandFolds(p, q, tris));
  EXPECT_LT(bandArea(p, 0, q, height, tris), 1.1 * least);
}

TEST(BandTiling, ABandThatDoesNotFoldStaysAdaptive) {
  const std::vector<Vec2> p = circle(5.0, 40, 0, 2 * std::numbers::pi);
  const std::vector<Vec2> q = circle(4.0, 31, 0.1, 2 * std::numbers::pi + 0.1, {0.3, -0.2});
  BandFold fold = BandFold::Kept;
  EXPECT_EQ(tileBand(p, q, 1.0, &fold), tileAdaptive(p, q));
  EXPECT_EQ(fold, BandFold::None);
  EXPECT_FALSE(bandFolds(p, q, tileAdaptive(p, q)));
}

// A rectangle 20 mm high whose right side stands at `right`, every point moved by Gaussian
// noise; zigzag: the right side turns back on itself within a pixel around y = 10 (up to
// 10.4, back to 9.85, on again), as a contour does where scanner noise crosses a shallow face.
std::vector<Vec2> noisyRectangle(double right, bool zigzag, double noise, std::mt19937& rng) {
  std::normal_distribution<double> g(0, noise);
  const double out = zigzag ? 0.3 : 0;  // the upper loop a little wider on the other sides
  std::vector<Vec2> loop;
  for (double y = 0; y < 20; y += 0.5) {
    if (zigzag && y >= 9.5 && y <= 10.9) continue;
    if (zigzag && y > 10.9 && loop.back().y < 10.9)
      for (const Vec2 z : {Vec2{-0.05, 10.0}, {-0.07, 10.4}, {0.12, 10.35}, {0.05, 10.1}, {-0.03, 9.9}, {0.15, 9.85}, {0.2, 10.2}})
        loop.push_back({right + z.x, z.y});
    loop.push_back({right + g(rng), y + 0.2 * g(rng)});
  }
  for (double x = right; x > 0; x -= 0.5) loop.push_back({x + g(rng), 20 + out + g(rng)});
  for (double y = 20; y > 0; y -= 0.5) loop.push_back({g(rng) - out, y + g(rng)});
  for (double x = 0; x < right; x += 0.5) loop.push_back({x + g(rng), g(rng) - out});
  return loop;
}

size_t foldingPairs(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& tris) {
  Mesh band;
  for (const Vec2 v : p) band.vertices.push_back({v.x, v.y, 0.0});
  for (const Vec2 v : q) band.vertices.push_back({v.x, v.y, 1.0});
  for (const auto& t : tris) band.triangles.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  return findSelfIntersections(band, 100000).pairs.size();
}

// Issue 17 (variety 4 maxillary, slab 18: 14 pairs): the upper contour zigzags within a
// pixel while the band leans 9 mm over a shallow face; both tilings fold there, and the
// untangled adaptive band does not.
TEST(BandTiling, ABandAcrossASubPixelZigzagIsUntangled) {
  std::mt19937 rng(90);
  std::uniform_real_distribution<double> u(0, 1);
  const double lean = 3 + 9 * u(rng), noise = 0.03 + 0.09 * u(rng);
  const std::vector<Vec2> p = noisyRectangle(20, false, noise, rng), q = noisyRectangle(20 + lean, true, noise, rng);
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  EXPECT_TRUE(bandFolds(p, q, tileAdaptive(p, q)));
  EXPECT_TRUE(bandFolds(p, q, bandTriangles(optimalPath(p, 0, q, 1), m, n)));  // every start
  BandFold fold = BandFold::None;
  const auto tris = tileBand(p, q, 0.45, &fold);
  EXPECT_EQ(fold, BandFold::Untangled);
  expectBandInvariants(tris, m, n);
  EXPECT_FALSE(bandFolds(p, q, tris));
}

// The rule over the family (seeds 1-30, lean 3-12 mm, noise 0.03-0.12 mm): untangling
// never adds a folding pair, and tileBand returns what untangling left. Today 25 of the
// 30 are untangled to no fold and 2 still fold (fewer pairs; the zigzag's noise can make
// the loop itself nearly touch): the floor below.
TEST(BandTiling, UntanglingNeverAddsAFoldOverTheZigzagFamily) {
  int untangled = 0, kept = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    const double lean = 3 + 9 * u(rng), noise = 0.03 + 0.09 * u(rng);
    const std::vector<Vec2> p = noisyRectangle(20, false, noise, rng), q = noisyRectangle(20 + lean, true, noise, rng);
    const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
    const BandPath walk = adaptivePath(p, q);
    const size_t before = foldingPairs(p, q, bandTriangles(walk, m, n));
    const auto after = bandTriangles(untangle(p, q, walk), m, n);
    expectBandInvariants(after, m, n);
    EXPECT_LE(foldingPairs(p, q, after), before);
    BandFold fold = BandFold::None;
    const auto tiled = tileBand(p, q, 0.45, &fold);
    EXPECT_EQ(bandFolds(p, q, tiled), fold == BandFold::Kept);
    untangled += fold == BandFold::Untangled;
    kept += fold == BandFold::Kept;
  }
  std::printf("zigzag family: %d untangled, %d still folding\n", untangled, kept);
  EXPECT_GE(untangled, 25);
}

}  // namespace
}  // namespace divitor::surface
