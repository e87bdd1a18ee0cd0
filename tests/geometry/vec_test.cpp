#include "core/geometry/vec.h"

#include <gtest/gtest.h>

namespace divitor {
namespace {

TEST(ClosestOnSegment, InsideBeyondTheEndsAndOnAPoint) {
  const Vec2 a{1, 1}, b{5, 1};
  const Vec2 mid = closestOnSegment(Vec2{3, 4}, a, b);
  EXPECT_DOUBLE_EQ(mid.x, 3);
  EXPECT_DOUBLE_EQ(mid.y, 1);
  const Vec2 before = closestOnSegment(Vec2{-2, -3}, a, b), after = closestOnSegment(Vec2{9, 2}, a, b);
  EXPECT_DOUBLE_EQ(before.x, 1);  // clamped to the ends
  EXPECT_DOUBLE_EQ(after.x, 5);
  const Vec2 point = closestOnSegment(Vec2{7, 7}, a, a);  // a degenerate segment: its point
  EXPECT_DOUBLE_EQ(point.x, 1);
  EXPECT_DOUBLE_EQ(point.y, 1);
  const Vec3 q = closestOnSegment(Vec3{1, 1, 2}, Vec3{0, 0, 0}, Vec3{2, 2, 2});
  EXPECT_NEAR(q.x, 4.0 / 3, 1e-12);
  EXPECT_NEAR(q.z, 4.0 / 3, 1e-12);
}

}  // namespace
}  // namespace divitor
