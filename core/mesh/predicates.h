#pragma once
// Exact-sign geometric predicates (Shewchuk, "Adaptive precision floating-point
// arithmetic and fast robust geometric predicates", 1997): a floating-point filter with
// his error bounds, and an exact expansion-arithmetic evaluation when the filter cannot
// decide. The sign is always exact; the magnitude is approximate.
#include "core/geometry/vec.h"

namespace divitor {

// Positive when a, b, c turn counter-clockwise, negative clockwise, zero when collinear.
// (Twice the signed area of the triangle.)
double orient2d(Vec2 a, Vec2 b, Vec2 c);

// Positive when d lies below the plane of a, b, c (a, b, c counter-clockwise seen from
// above, i.e. from the side their normal (b−a)×(c−a) points to), negative above, zero
// when coplanar: det[a−d; b−d; c−d], Shewchuk's convention.
double orient3d(Vec3 a, Vec3 b, Vec3 c, Vec3 d);

}  // namespace divitor
