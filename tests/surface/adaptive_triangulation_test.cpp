// Band invariants of the adaptive tiler on random star-shaped pairs, and its area against
// the optimal (Fuchs–Kedem–Uselton) tiling.
#include "core/surface/adaptive_triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "core/surface/optimal_tiling.h"

namespace divitor::surface {
namespace {

std::vector<Vec2> randomStar(std::mt19937& rng, int n, Vec2 centre, double base) {
  std::uniform_real_distribution<double> radius(0.7 * base, 1.3 * base), jitter(-0.3, 0.3);
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * (i + 0.5 + jitter(rng)) / n;
    const double r = radius(rng);
    out.push_back({centre.x + r * std::cos(a), centre.y + r * std::sin(a)});
  }
  return out;
}

// Every edge of P (forward) and of Q (backward) used by exactly one triangle; m+n triangles.
void expectBandInvariants(const std::vector<BandTriangle>& tris, int m, int n) {
  ASSERT_EQ(tris.size(), static_cast<size_t>(m + n));
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : tris) {
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    for (int k = 0; k < 3; ++k) ++uses[{t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]}];
  }
  for (int i = 0; i < m; ++i) EXPECT_EQ((uses[{i, (i + 1) % m}]), 1) << "P edge " << i;
  for (int j = 0; j < n; ++j) EXPECT_EQ((uses[{m + (j + 1) % n, m + j}]), 1) << "Q edge " << j;
}

TEST(AdaptiveTriangulation, RandomStarPairsKeepTheBandInvariants) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> count(5, 90);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = count(rng), n = count(rng);
    const auto p = randomStar(rng, m, {0, 0}, 10);
    const auto q = randomStar(rng, n, {1.5, -1}, 9);
    expectBandInvariants(tileAdaptive(p, q), m, n);
  }
}

TEST(AdaptiveTriangulation, AreaIsWithinASmallFactorOfTheOptimalTiling) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> count(12, 60);
  double worst = 0, sum = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const int m = count(rng), n = count(rng);
    const auto p = randomStar(rng, m, {0, 0}, 10);
    const auto q = randomStar(rng, n, {0.5, 0.3}, 10);
    const auto adaptive = tileAdaptive(p, q);
    const BandPath best = optimalPath(p, 0, q, 1);
    const auto optimal = bandTriangles(best, m, n);
    expectBandInvariants(optimal, m, n);
    const double ratio = bandArea(p, 0, q, 1, adaptive) / bandArea(p, 0, q, 1, optimal);
    EXPECT_GE(ratio, 1 - 1e-9);  // the reference is optimal
    worst = std::max(worst, ratio);
    sum += ratio;
  }
  // Random stars with ±30 % radii are far rougher than slice contours one voxel apart.
  EXPECT_LT(worst, 1.4) << "adaptive band area / optimal";
  EXPECT_LT(sum / trials, 1.1) << "mean adaptive band area / optimal";
}

TEST(AdaptiveTriangulation, IdenticalLoopsGiveAVerticalWall) {
  std::mt19937 rng(3);
  const auto p = randomStar(rng, 30, {0, 0}, 5);
  const auto tris = tileAdaptive(p, p);
  expectBandInvariants(tris, 30, 30);
  // Each triangle joins a point to itself one layer up or to a neighbour: area = perimeter × 1.
  double perimeter = 0;
  for (size_t i = 0; i < p.size(); ++i) perimeter += norm(p[(i + 1) % p.size()] - p[i]);
  EXPECT_NEAR(bandArea(p, 0, p, 1, tris), perimeter, 1e-9 * perimeter);
}

}  // namespace
}  // namespace divitor::surface
