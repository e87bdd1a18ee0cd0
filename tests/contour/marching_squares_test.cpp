#include "core/contour/marching_squares.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/contour/contour.h"

namespace divitor::contour {
namespace {

// A disc of radius r rendered with partial-volume grey values (8×8 supersampling), as a
// CT slice renders a plaster edge.
std::vector<float> discImage(int n, Vec2 c, double r) {
  std::vector<float> v(static_cast<size_t>(n * n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      int inside = 0;
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx)
          inside += norm(Vec2{x + (sx + 0.5) / 8 - 0.5, y + (sy + 0.5) / 8 - 0.5} - c) < r;
      v[static_cast<size_t>(y * n + x)] = static_cast<float>(-1000 + 2800 * inside / 64.0);
    }
  return v;
}

TEST(MarchingSquares, DiscRadiusIsSubPixelAccurate) {
  const Vec2 c{31.37, 29.81};
  for (const double r : {5.3, 12.7, 20.2}) {
    const auto img = discImage(64, c, r);
    const auto loops = isoContours(GreyImage{img.data(), 64, 64}, 400);
    ASSERT_EQ(loops.size(), 1u);
    double sum = 0;
    for (const Vec2 p : loops[0]) sum += norm(p - c) - r;
    EXPECT_LT(std::abs(sum / static_cast<double>(loops[0].size())), 0.05) << "radius " << r;
    EXPECT_GT(orientedArea(loops[0]), 0);  // material on the left: counter-clockwise
  }
}

TEST(MarchingSquares, WidthOfABarIsNotBiasedByAPixel) {
  // A bar from x = 10.3 to x = 20.3 (width 10): pixel-centre boundaries would give 9.
  const int n = 32;
  std::vector<float> v(static_cast<size_t>(n * n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double cover = std::clamp(std::min(x + 0.5 - 10.3, 20.3 - (x - 0.5)), 0.0, 1.0);
      v[static_cast<size_t>(y * n + x)] = static_cast<float>(y > 4 && y < 27 ? -1000 + 2800 * cover : -1000);
    }
  const auto loops = isoContours(GreyImage{v.data(), n, n}, 400);
  ASSERT_EQ(loops.size(), 1u);
  double lo = 1e9, hi = -1e9;
  for (const Vec2 p : loops[0])
    if (p.y > 8 && p.y < 22) {
      lo = std::min(lo, p.x);
      hi = std::max(hi, p.x);
    }
  EXPECT_NEAR(hi - lo, 10.0, 0.02);
}

TEST(MarchingSquares, SaddleFollowsTheCellCentreAverage) {
  const std::vector<float> v{1, 0, 0, 1};  // diagonal material corners
  // Centre average 0.5: above an iso of 0.4 the two corners connect (one loop) ...
  EXPECT_EQ(isoContours(GreyImage{v.data(), 2, 2}, 0.4).size(), 1u);
  // ... below an iso of 0.6 they stay apart (two loops).
  EXPECT_EQ(isoContours(GreyImage{v.data(), 2, 2}, 0.6).size(), 2u);
}

TEST(MarchingSquares, MaterialTouchingTheBorderGivesClosedLoops) {
  std::vector<int16_t> v(16 * 16, 1000);
  const auto loops = isoContours(GreyImage16{v.data(), 16, 16}, 0);
  ASSERT_EQ(loops.size(), 1u);
  // Half a pixel beyond the centres, corners cut by the diagonal of their cell.
  EXPECT_NEAR(orientedArea(loops[0]), 16.0 * 16.0 - 4 * 0.125, 1e-9);
}

TEST(MarchingSquares, AnnulusGivesOuterAndHole) {
  const int n = 48;
  std::vector<float> v(static_cast<size_t>(n * n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double d = norm(Vec2{x - 23.5, y - 23.5});
      v[static_cast<size_t>(y * n + x)] = static_cast<float>(d > 8 && d < 18 ? 1 : 0);
    }
  const Layer layer = layerFromLoops(isoContours(GreyImage{v.data(), n, n}, 0.5), 0);
  ASSERT_EQ(layer.contours.size(), 2u);
  int holes = 0;
  for (const auto& c : layer.contours) {
    holes += c.hole;
    EXPECT_EQ(c.hole, orientedArea(c.points) < 0);
    EXPECT_EQ(c.hole, c.parent >= 0);
  }
  EXPECT_EQ(holes, 1);
}

TEST(MarchingSquares, EmptyAndUniformImagesGiveNoLoops) {
  std::vector<float> v(100, -1000.0f);
  EXPECT_TRUE(isoContours(GreyImage{v.data(), 10, 10}, 0).empty());
}

}  // namespace
}  // namespace divitor::contour
