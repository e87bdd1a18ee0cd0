// The occlusion rotation on its own: right-handed, the degenerate direction, the sign trap.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error/error.h"
#include "core/ortho/occlusion.h"

namespace divitor::ortho {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

NeedleMark mark(batch::Arch role, Vec3 tip) {
  NeedleMark m;
  m.role = role;
  m.tip = tip;
  return m;
}

void expectRotationTakesToZ(const Mat3& r, Vec3 v) {
  const Vec3 z = r * normalized(v);
  EXPECT_NEAR(z.x, 0, 1e-12);
  EXPECT_NEAR(z.y, 0, 1e-12);
  EXPECT_NEAR(z.z, 1, 1e-12);
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
  const Mat3 i = r * r.transposed();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(i(a, b), a == b ? 1 : 0, 1e-12);
}

TEST(OcclusionRotation, RightHandedForManyDirections) {
  for (double ax : {-9.0, -3.0, 0.0, 1.0, 5.0})
    for (double ay : {-7.0, 0.0, 2.0, 10.0}) {
      const Vec3 v{std::sin(ay * kDeg), -std::sin(ax * kDeg), std::cos(ax * kDeg) * std::cos(ay * kDeg)};
      expectRotationTakesToZ(occlusionRotation(v * 17.0), v);
    }
}

TEST(OcclusionRotation, IdentityWhenMarksStraightAbove) {
  const Mat3 r = occlusionRotation({0, 0, 15});
  EXPECT_NEAR(rotationAngleDeg(r), 0, 1e-12);
}

TEST(OcclusionRotation, YRowStaysInThePlaneOfPatientYAndTheAxis) {
  // Gram–Schmidt from Y_w: the Y row has no x component for a pure x-tilt.
  const Mat3 r = occlusionRotation({0, -std::sin(3 * kDeg), std::cos(3 * kDeg)});
  EXPECT_NEAR(r(1, 0), 0, 1e-12);
  EXPECT_NEAR(rotationAngleDeg(r), 3, 1e-9);
}

TEST(OcclusionRotation, ParallelToPatientYUsesAnotherReferenceAxis) {
  for (Vec3 v : {Vec3{0, 1, 0}, Vec3{0, -4, 0}, Vec3{1e-9, 1, 1e-9}, Vec3{0.1, 1, 0.2}}) {
    const Mat3 r = occlusionRotation(v);
    expectRotationTakesToZ(r, v);
    for (double e : r.m) EXPECT_TRUE(std::isfinite(e));
  }
}

TEST(OcclusionRotation, ZeroVectorIsAnError) {
  EXPECT_THROW(occlusionRotation({0, 0, 0}), Error);
  EXPECT_THROW(occlusionRotation({NAN, 0, 1}), Error);
}

TEST(OcclusionRotation, LiteralReversedVectorWouldTurnTheModelOver) {
  // The trap: V_err taken mandible − maxillary points along −z and gives ≈180°.
  EXPECT_NEAR(rotationAngleDeg(occlusionRotation({0.3, -0.2, -15})), 180, 2);
}

TEST(ComputeOcclusion, SmallSlopeAndTipsMeet) {
  const Vec3 lower{-25, 18, 94}, v{0.52, -0.79, 14.97};
  const OcclusionCorrection c =
      computeOcclusion(mark(batch::Arch::Maxillary, lower + v), mark(batch::Arch::Mandible, lower));
  EXPECT_LT(c.slopeDeg, 5);
  EXPECT_NEAR(c.distZ, 14.97, 1e-12);
  EXPECT_NEAR(c.maxillary.determinant(), 1, 1e-12);
  EXPECT_NEAR(c.mandible.determinant(), 1, 1e-12);
  const Vec3 a = c.maxillary.applyToPoint(lower + v), b = c.mandible.applyToPoint(lower);
  EXPECT_NEAR(norm(a - b), 0, 1e-9);
  EXPECT_NEAR(c.mandible.translationPart().z, norm(v), 1e-12);
}

TEST(ComputeOcclusion, MarksOfTheWrongRoleAreRefused) {
  const Vec3 upper{-25, 18, 110}, lower{-25.5, 18.8, 95};
  try {
    computeOcclusion(mark(batch::Arch::Mandible, lower), mark(batch::Arch::Maxillary, upper), "exam A1");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exam A1: marks swapped"), std::string::npos) << e.what();
  }
}

TEST(ComputeOcclusion, ABoxTurnedOverIsSetUprightAboutTheVertical) {
  // The maxillary below the mandible (the box the other way round on the bed): V_err runs
  // along -z, R turns it onto +z about patient y, and the tips still meet.
  const Vec3 upper{-25, 18, 95}, lower{-25.5, 18.8, 110};
  const OcclusionCorrection c = computeOcclusion(mark(batch::Arch::Maxillary, upper), mark(batch::Arch::Mandible, lower), "exam A1");
  EXPECT_TRUE(c.boxTurned);
  EXPECT_NEAR(c.rotation(1, 1), 1.0, 5e-3);  // Y stays patient y (up to the slope)
  EXPECT_GT(c.slopeDeg, 175.0);
  const Vec3 up = c.maxillary.applyToPoint(upper), low = c.mandible.applyToPoint(lower);
  EXPECT_LT(norm(up - low), 1e-9);
  // The bed slope is that of the box's own axis: the tips' 0.5/0.8 mm offset over 15 mm.
  EXPECT_LT(std::hypot(c.tiltXDeg, c.tiltYDeg), 4.0);
  // The same vector leaning 30 degrees from the bed axis is refused either way round.
  EXPECT_THROW(computeOcclusion(mark(batch::Arch::Maxillary, {0, 0, 100}), mark(batch::Arch::Mandible, {8.66, 0, 115})),
               Error);
}

TEST(ComputeOcclusion, ImplausibleMarksAreRefused) {
  // Lying sideways: not a bed slope.
  EXPECT_THROW(computeOcclusion(mark(batch::Arch::Maxillary, {10, 0, 100}), mark(batch::Arch::Mandible, {0, 0, 100})),
               Error);
  // The same point twice.
  EXPECT_THROW(computeOcclusion(mark(batch::Arch::Maxillary, {0, 0, 100}), mark(batch::Arch::Mandible, {0, 0, 99.9})),
               Error);
}

TEST(OccludedModel, MergesBothArchesInTheOcclusionFrame) {
  const Vec3 lower{-25, 18, 94}, v{0.5, -0.8, 15};
  const OcclusionCorrection c =
      computeOcclusion(mark(batch::Arch::Maxillary, lower + v), mark(batch::Arch::Mandible, lower));
  Mesh up, down;
  up.vertices = {lower + v, lower + v + Vec3{1, 0, 0}, lower + v + Vec3{0, 1, 0}};
  up.triangles = {{0, 1, 2}};
  down.vertices = {lower, lower + Vec3{0, 0, -1}, lower + Vec3{1, 0, -1}, lower + Vec3{0, 1, -1}};
  down.triangles = {{0, 1, 2}, {1, 2, 3}};
  const Mesh m = occludedModel(up, down, c);
  ASSERT_EQ(m.vertices.size(), 7u);
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[2][0], 4u);  // the mandible's indices shifted
  EXPECT_NEAR(norm(m.vertices[0] - m.vertices[3]), 0, 1e-9);  // the tips meet
  EXPECT_TRUE(m.labels.empty());
}

}  // namespace
}  // namespace divitor::ortho
