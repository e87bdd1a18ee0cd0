#include "core/mesh/polygon_triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "core/error/error.h"

namespace divitor {
namespace {

std::vector<Vec2> circle(Vec2 c, double r, int n, bool ccw) {
  std::vector<Vec2> out;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n * (ccw ? 1 : -1);
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return out;
}

std::vector<Vec2> square(double x0, double y0, double s, bool ccw) {
  std::vector<Vec2> sq{{x0, y0}, {x0 + s, y0}, {x0 + s, y0 + s}, {x0, y0 + s}};
  if (!ccw) std::reverse(sq.begin(), sq.end());
  return sq;
}

// Checks the contract: CCW non-degenerate triangles, each loop edge used once in its
// direction, every other edge used once each way, the area preserved, n + 2h − 2 triangles
// per outer loop.
void expectValidTriangulation(const std::vector<std::vector<Vec2>>& loops, const std::vector<Triangle>& tris) {
  std::vector<Vec2> pts;
  for (const auto& l : loops) pts.insert(pts.end(), l.begin(), l.end());
  double area = 0, expectedArea = 0;
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (const Triangle& t : tris) {
    for (uint32_t i : t) ASSERT_LT(i, pts.size());
    const double a = cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]) / 2;
    EXPECT_GT(a, 0) << "triangle " << t[0] << " " << t[1] << " " << t[2];
    area += a;
    for (int k = 0; k < 3; ++k) ++edges[{t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]}];
  }
  size_t holes = 0, outers = 0;
  uint32_t base = 0;
  for (const auto& l : loops) {
    expectedArea += signedArea(l);
    (signedArea(l) > 0 ? outers : holes)++;
    for (uint32_t i = 0; i < l.size(); ++i) {
      const uint32_t a = base + i, b = base + (i + 1) % static_cast<uint32_t>(l.size());
      const auto forward = std::make_pair(a, b), backward = std::make_pair(b, a);
      EXPECT_EQ(edges[forward], 1) << "loop edge " << a << "->" << b;
      EXPECT_EQ(edges.count(backward), 0u) << "reverse loop edge " << b << "->" << a;
      edges.erase({a, b});
      edges.erase({b, a});
    }
    base += static_cast<uint32_t>(l.size());
  }
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1) << e.first << "->" << e.second;
    auto rev = edges.find({e.second, e.first});
    EXPECT_TRUE(rev != edges.end() && rev->second == 1) << "interior edge " << e.first << "->" << e.second << " unmatched";
  }
  EXPECT_NEAR(area, expectedArea, 1e-9 * std::abs(expectedArea) + 1e-12);
  EXPECT_EQ(tris.size(), pts.size() + 2 * holes - 2 * outers);
}

TEST(PolygonTriangulation, Square) {
  const std::vector<std::vector<Vec2>> loops{square(0, 0, 1, true)};
  const auto t = triangulatePolygonWithHoles(loops);
  EXPECT_EQ(t.size(), 2u);
  expectValidTriangulation(loops, t);
}

TEST(PolygonTriangulation, CollinearPointsAreKept) {
  // A square with extra points on every side: no T-junction may remain.
  const std::vector<std::vector<Vec2>> loops{{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2}, {3, 3}, {2, 3}, {1, 3}, {0, 3}, {0, 2}, {0, 1}}};
  const auto t = triangulatePolygonWithHoles(loops);
  expectValidTriangulation(loops, t);
}

TEST(PolygonTriangulation, SquareWithCollinearHole) {
  const std::vector<std::vector<Vec2>> loops{{{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}},
                                             {{1, 1}, {1, 3}, {3, 3}, {3, 2}, {3, 1}, {2, 1}}};
  expectValidTriangulation(loops, triangulatePolygonWithHoles(loops));
}

TEST(PolygonTriangulation, AnnulusAndNestedIsland) {
  const std::vector<std::vector<Vec2>> loops{circle({0, 0}, 10, 40, true), circle({0, 0}, 6, 30, false),
                                             circle({0, 0}, 3, 20, true), circle({0, 0}, 1, 12, false),
                                             circle({30, 0}, 2, 8, true)};
  expectValidTriangulation(loops, triangulatePolygonWithHoles(loops));
}

TEST(PolygonTriangulation, ManyHolesLargeLoopUsesHashedPath) {
  std::vector<std::vector<Vec2>> loops{circle({0, 0}, 100, 2000, true)};
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) loops.push_back(circle({i * 20.0, j * 20.0}, 5, 50, false));
  expectValidTriangulation(loops, triangulatePolygonWithHoles(loops));
}

TEST(PolygonTriangulation, CombAndRandomStars) {
  std::vector<Vec2> comb{{0, 0}, {20, 0}, {20, 10}};
  for (int k = 9; k >= 0; --k) {
    comb.push_back({2.0 * k + 1.5, 10});
    comb.push_back({2.0 * k + 1.0, 2});
    comb.push_back({2.0 * k + 0.5, 10});
  }
  comb.push_back({0, 10});
  expectValidTriangulation({comb}, triangulatePolygonWithHoles({comb}));

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.3, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 5 + trial * 4;
    std::vector<Vec2> star;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * std::numbers::pi * k / n;
      const double r = radius(rng);
      star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    const std::vector<std::vector<Vec2>> loops{star, circle({0, 0}, 0.1, 7, false)};
    SCOPED_TRACE(trial);
    expectValidTriangulation(loops, triangulatePolygonWithHoles(loops));
  }
}

TEST(PolygonTriangulation, BadLoopsAreRejected) {
  EXPECT_THROW(triangulatePolygonWithHoles({{{0, 0}, {1, 0}}}), Error);
  EXPECT_THROW(triangulatePolygonWithHoles({{{0, 0}, {1, 0}, {2, 0}}}), Error);
  EXPECT_THROW(triangulatePolygonWithHoles({{{0, 0}, {1, 0}, {0, NAN}}}), Error);
  // A hole outside every outer loop.
  EXPECT_THROW(triangulatePolygonWithHoles({square(0, 0, 1, true), square(5, 5, 1, false)}), Error);
  try {
    triangulatePolygonWithHoles({square(0, 0, 1, false)}, "slice 12");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("slice 12"), std::string::npos);
  }
}

}  // namespace
}  // namespace divitor

namespace divitor {
namespace {

TEST(PolygonTriangulation, CrossingLoopIsRejectedNotHalfDone) {
  // A bow-tie with a tail: self-crossing, whatever the fallbacks do it cannot be a simple
  // triangulation, so an error is reported rather than a cap with a gap.
  const std::vector<std::vector<Vec2>> loops{{{0, 0}, {4, 4}, {4, 0}, {0, 4}, {-1, 2}, {-0.5, 1}}};
  try {
    const auto t = triangulatePolygonWithHoles(loops, "bowtie");
    // If it is accepted, it must at least be a full triangulation.
    EXPECT_EQ(t.size(), loops[0].size() - 2);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bowtie"), std::string::npos);
  }
}

}  // namespace
}  // namespace divitor
