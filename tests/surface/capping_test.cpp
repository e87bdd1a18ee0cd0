// Caps on loops with a division chord: the chord's points are interpolated in floating
// point, so they are only nearly collinear; the cap must not clip them as slivers.
#include "core/surface/capping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>

#include "core/surface/loop_cut.h"

namespace divitor::surface {
namespace {

double twiceArea(const std::vector<Vec2>& pts, const Triangle& t) {
  return cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
}

TEST(Capping, ChordRunsAreFannedWithoutSlivers) {
  // A skewed quadrilateral-ish father cut by a long oblique chord into two parts, each
  // capped with a hole: every triangle must have a real area.
  std::vector<Vec2> father;
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * 3.14159265358979 * k / 40;
    father.push_back({13.7 * std::cos(a) + 0.31, 7.9 * std::sin(a) - 0.17});
  }
  std::vector<Vec2> points = father;
  IndexLoop whole(father.size());
  std::iota(whole.begin(), whole.end(), 0);
  const auto [first, second] = cutLoop(whole, 3, 24, points, 0.137);
  for (const IndexLoop* part : {&first, &second}) {
    const std::vector<Vec2> loop = pointsOf(*part, points);
    std::vector<uint32_t> ids(loop.size());
    std::iota(ids.begin(), ids.end(), 0u);
    // A small hole near the middle of the part's arc (the chord points would pull a plain
    // average onto the chord).
    Vec2 c{0, 0};
    int arcPoints = 0;
    for (const int i : *part)
      if (i < static_cast<int>(father.size())) {
        c = c + points[static_cast<size_t>(i)];
        ++arcPoints;
      }
    c = c * (1.0 / arcPoints);
    std::vector<Vec2> hole{c + Vec2{0.5, 0}, c + Vec2{0, -0.5}, c + Vec2{-0.5, 0}, c + Vec2{0, 0.5}};  // clockwise
    std::vector<uint32_t> holeIds(hole.size());
    std::iota(holeIds.begin(), holeIds.end(), static_cast<uint32_t>(loop.size()));
    const auto tris = capTriangles({{&loop, &ids}, {&hole, &holeIds}}, true);
    std::vector<Vec2> all = loop;
    all.insert(all.end(), hole.begin(), hole.end());
    EXPECT_EQ(tris.size(), all.size());  // n + 2h - 2 with h = 1
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const Triangle& t : tris) {
      EXPECT_GT(std::abs(twiceArea(all, t)), 1e-4) << t[0] << " " << t[1] << " " << t[2];
      for (int k = 0; k < 3; ++k) ++edges[{t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]}];
    }
    // Every loop edge once, in the loop's direction (a top cap of a counter-clockwise loop).
    for (size_t i = 0; i < loop.size(); ++i)
      EXPECT_EQ((edges[{static_cast<uint32_t>(i), static_cast<uint32_t>((i + 1) % loop.size())}]), 1) << i;
  }
}

}  // namespace
}  // namespace divitor::surface
