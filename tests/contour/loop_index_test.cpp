// The grid-bucketed queries give exactly the answers of the plain scans they replace.
#include "core/contour/loop_index.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/contour/medial_axis.h"

namespace divitor::contour {
namespace {

std::vector<Vec2> wavyRing(Vec2 c, double r, double wave, int n) {
  std::vector<Vec2> loop;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n;
    const double rr = r * (1 + wave * std::sin(7 * t));
    loop.push_back({c.x + rr * std::cos(t), c.y + rr * std::sin(t)});
  }
  return loop;
}

TEST(LoopIndex, MatchesThePlainScansEverywhere) {
  // A wavy outer boundary with a hole, and points inside, outside, near and on the edges.
  const std::vector<std::vector<Vec2>> loops{wavyRing({1, 2}, 10, 0.2, 400), wavyRing({2, 1}, 3, 0.1, 90)};
  const LoopIndex index(loops);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-14, 16);
  for (int k = 0; k < 20000; ++k) {
    Vec2 p{u(random), u(random)};
    if (k % 4 == 0) p = loops[0][static_cast<size_t>(k) % loops[0].size()];  // on a vertex
    if (k % 4 == 1) {  // on an edge's line of the grid: a vertex's height
      const Vec2 v = loops[1][static_cast<size_t>(k) % loops[1].size()];
      p.y = v.y;
    }
    bool plain = false;
    for (const auto& loop : loops) plain ^= insideLoop(loop, p);
    ASSERT_EQ(index.inside(p), plain) << p.x << ", " << p.y;
    ASSERT_EQ(index.distance(p), distanceToLoops(loops, p)) << p.x << ", " << p.y;
  }
}

TEST(LoopIndex, FarPointsAndATinyLoop) {
  const std::vector<std::vector<Vec2>> loops{{{0, 0}, {1e-3, 0}, {0, 1e-3}}};
  const LoopIndex index(loops);
  for (const Vec2 p : {Vec2{5, 5}, Vec2{-3, 0.0005}, Vec2{0.0002, 0.0002}, Vec2{1e-3, 0}}) {
    EXPECT_EQ(index.distance(p), distanceToLoops(loops, p));
    EXPECT_EQ(index.inside(p), insideLoop(loops[0], p));
  }
}

// Degenerate input the medial axis can hand over: no loop at all (a father whose loops were
// all dropped) and a loop flattened to a line (a zero-area bounding box).
TEST(LoopIndex, NoLoopsAndAFlatLoop) {
  const LoopIndex none(std::vector<std::vector<Vec2>>{});
  EXPECT_TRUE(std::isinf(none.distance({1, 2})));
  EXPECT_FALSE(none.inside({1, 2}));

  const std::vector<std::vector<Vec2>> flat{{{0, 3}, {2, 3}, {5, 3}}};
  const LoopIndex index(flat);
  for (const Vec2 p : {Vec2{1, 3}, Vec2{1, 4}, Vec2{-2, 3}, Vec2{6, 2.5}, Vec2{2.5, 3}}) {
    EXPECT_EQ(index.distance(p), distanceToLoops(flat, p)) << p.x << ", " << p.y;
    EXPECT_EQ(index.inside(p), insideLoop(flat[0], p)) << p.x << ", " << p.y;
  }
}

}  // namespace
}  // namespace divitor::contour
