#include "core/mesh/rigid_transform.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/error/error.h"
#include "core/mesh/primitives.h"
#include "core/mesh/validation.h"

namespace divitor {
namespace {

TEST(RigidTransform, RotationComposeInverse) {
  const Transform r = Transform::rotation({0, 0, 1}, std::numbers::pi / 2);
  const Vec3 p = r.applyToPoint({1, 0, 0});
  EXPECT_NEAR(p.x, 0, 1e-15);
  EXPECT_NEAR(p.y, 1, 1e-15);
  EXPECT_TRUE(r.isRigid());
  EXPECT_NEAR(r.determinant(), 1, 1e-15);
  const Transform t = compose(Transform::translation({5, 0, 0}), r);  // rotate, then move
  const Vec3 q = t.applyToPoint({1, 0, 0});
  EXPECT_NEAR(q.x, 5, 1e-15);
  EXPECT_NEAR(q.y, 1, 1e-15);
  const Vec3 back = t.rigidInverse().applyToPoint(q);
  EXPECT_NEAR(back.x, 1, 1e-15);
  EXPECT_NEAR(back.y, 0, 1e-15);
  Transform mirror;
  mirror(0, 0) = -1;
  EXPECT_FALSE(mirror.isRigid());
  EXPECT_EQ(mirror.determinant(), -1);
  Transform scaled;
  scaled(1, 1) = 2;
  EXPECT_FALSE(scaled.isRigid());
}

TEST(RigidTransform, MeshStaysValidAndMirrorKeepsOutward) {
  Mesh m = makeTorus({0, 0, 0}, 5, 1, 16, 8);
  const double volume = validateMesh(m).volume;
  transformMesh(m, compose(Transform::translation({1, 2, 3}), Transform::rotation({1, 1, 0}, 0.3)));
  MeshReport r = validateMesh(m);
  EXPECT_TRUE(r.valid());
  EXPECT_NEAR(r.volume, volume, 1e-9 * volume);
  Transform mirror;
  mirror(2, 2) = -1;
  transformMesh(m, mirror);
  r = validateMesh(m);
  EXPECT_TRUE(r.valid());
  EXPECT_NEAR(r.volume, volume, 1e-9 * volume);
  Transform projective;
  projective(3, 0) = 0.1;
  EXPECT_THROW(transformMesh(m, projective), Error);
  Transform singular;
  singular(2, 2) = 0;
  EXPECT_THROW(transformMesh(m, singular), Error);
}

}  // namespace
}  // namespace divitor
