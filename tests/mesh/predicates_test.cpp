// orient2d / orient3d against exact answers: configurations whose sign is known in closed
// form at a resolution of single ulps, where a plain floating-point determinant errs.
#include "core/mesh/predicates.h"

#include <gtest/gtest.h>

#include <cmath>

namespace divitor {

namespace {

int sign(double v) { return (v > 0) - (v < 0); }

// The textbook determinant, for comparison: it must be wrong somewhere on these grids,
// or the grids would not test the exact path.
double naiveOrient2d(Vec2 a, Vec2 b, Vec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

}  // namespace

TEST(Predicates, Orient2dSignsAndSymmetries) {
  const Vec2 a{0, 0}, b{1, 0}, c{0, 1};
  EXPECT_GT(orient2d(a, b, c), 0);
  EXPECT_LT(orient2d(a, c, b), 0);
  EXPECT_EQ(orient2d(a, b, Vec2{2, 0}), 0);
  EXPECT_EQ(orient2d(a, a, c), 0);
  EXPECT_NEAR(orient2d(a, b, c), 1.0, 1e-15);  // twice the area
  // A cyclic shift keeps the sign, a swap flips it.
  const Vec2 p{0.3, 0.7}, q{-1.9, 2.25}, r{5.5, -0.125};
  EXPECT_EQ(sign(orient2d(p, q, r)), sign(orient2d(q, r, p)));
  EXPECT_EQ(sign(orient2d(p, q, r)), -sign(orient2d(q, p, r)));
}

// p = (x, y) against the line through (12, 12) and (24, 24): orient2d = 12 (y − x) exactly,
// so its sign is sign(y − x), for x and y a few ulps around 0.5 (the example of Kettner et
// al., "Classroom examples of robustness problems in geometric computations", 2008).
TEST(Predicates, Orient2dIsExactOneUlpFromALine) {
  const double ulp = std::ldexp(1.0, -53);  // the spacing of doubles in [0.5, 1)
  const Vec2 b{12, 12}, c{24, 24};
  int naiveWrong = 0;
  for (int i = 0; i < 256; ++i)
    for (int j = 0; j < 256; ++j) {
      const Vec2 p{0.5 + i * ulp, 0.5 + j * ulp};
      ASSERT_EQ(sign(orient2d(p, b, c)), sign(j - i)) << i << " " << j;
      naiveWrong += sign(naiveOrient2d(p, b, c)) != sign(j - i);
    }
  EXPECT_GT(naiveWrong, 0) << "the grid must defeat the plain determinant";
}

TEST(Predicates, Orient3dSignsAndCoplanarity) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  // Shewchuk's convention: positive when d lies below the plane of a, b, c (counter-clockwise seen from above).
  EXPECT_GT(orient3d(a, b, c, Vec3{0.2, 0.2, -1}), 0);
  EXPECT_LT(orient3d(a, b, c, Vec3{0.2, 0.2, 1}), 0);
  EXPECT_EQ(orient3d(a, b, c, Vec3{5, -7, 0}), 0);
  EXPECT_EQ(orient3d(a, b, b, Vec3{1, 2, 3}), 0);
  EXPECT_NEAR(orient3d(a, b, c, Vec3{0, 0, -1}), 1.0, 1e-15);  // six times the volume
  // An even permutation keeps the sign, an odd one flips it.
  const Vec3 p{0.1, 0.2, 0.3}, q{1.7, -0.4, 2.2}, r{-3.1, 0.9, 0.05}, s{0.6, 0.6, -1.4};
  EXPECT_EQ(sign(orient3d(p, q, r, s)), sign(orient3d(q, r, p, s)));
  EXPECT_EQ(sign(orient3d(p, q, r, s)), -sign(orient3d(q, p, r, s)));
}

// d = (x, y, 3) against the vertical plane y = x through (12,12,0), (24,24,0), (12,12,7):
// det[a−d; b−d; c−d] = 84 (y − x) exactly, so its sign is sign(y − x) a few ulps from it.
TEST(Predicates, Orient3dIsExactOneUlpFromAPlane) {
  const double ulp = std::ldexp(1.0, -48);
  const Vec3 a{12, 12, 0}, b{24, 24, 0}, c{12, 12, 7};
  for (int i = -48; i <= 48; ++i)
    for (int j = -48; j <= 48; ++j) {
      const Vec3 d{18 + i * ulp, 18 + j * ulp, 3};
      ASSERT_EQ(sign(orient3d(a, b, c, d)), sign(j - i)) << i << " " << j;
    }
}

// Far from the origin and with tiny features (a cast 300 mm off the scanner's centre, a
// 1e-9 mm step): the sign still follows the exact geometry.
TEST(Predicates, ExactFarFromTheOriginAtTinyScales) {
  const Vec3 o{312.5, -287.25, 1024.0};
  const Vec3 a = o + Vec3{0, 0, 0}, b = o + Vec3{1, 0, 0}, c = o + Vec3{0, 1, 0};
  for (const double h : {1e-6, 1e-9, 1e-12}) {
    EXPECT_LT(orient3d(a, b, c, o + Vec3{0.25, 0.25, h}), 0) << h;
    EXPECT_GT(orient3d(a, b, c, o + Vec3{0.25, 0.25, -h}), 0) << h;
  }
  EXPECT_EQ(orient3d(a, b, c, o + Vec3{0.25, 0.5, 0}), 0);
  const Vec2 p{312.5, -287.25};
  EXPECT_EQ(orient2d(p, Vec2{313.5, -287.25}, Vec2{314.5, -287.25}), 0);
  EXPECT_GT(orient2d(p, Vec2{313.5, -287.25}, Vec2{314.5, -287.25 + 1e-12}), 0);
}

}  // namespace divitor
