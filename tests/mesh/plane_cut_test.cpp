#include "core/mesh/plane_cut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error/error.h"
#include "core/mesh/primitives.h"
#include "core/mesh/validation.h"

namespace divitor {
namespace {

TEST(PlaneCut, CubeSectionIsASquareAndTheCappedHalfIsClosed) {
  const Mesh cube = makeBox({0, 0, 0}, {10, 10, 10});
  for (bool cap : {true, false}) {
    SCOPED_TRACE(cap);
    const PlaneCut cut = cutByPlane(cube, {{0, 0, 4}, {0, 0, 1}}, cap);
    ASSERT_EQ(cut.sections.size(), 1u);
    EXPECT_TRUE(cut.sections[0].closed);
    EXPECT_NEAR(cut.sections[0].length, 40, 1e-9);
    for (const Vec3& p : cut.sections[0].points) EXPECT_NEAR(p.z, 4, 1e-12);
    const MeshReport r = validateMesh(cut.kept);
    if (cap) {
      EXPECT_TRUE(r.valid()) << r.describe();
      EXPECT_NEAR(r.volume, 400, 1e-9);
      EXPECT_NEAR(r.area, 2 * 100 + 4 * 40, 1e-9);
      EXPECT_GT(cut.capTriangles, 0u);
    } else {
      EXPECT_FALSE(r.closed());
      EXPECT_EQ(cut.capTriangles, 0u);
      EXPECT_NEAR(r.area, 100 + 4 * 40, 1e-9);
    }
  }
}

TEST(PlaneCut, ObliquePlaneThroughVertices) {
  // The plane x + y = 10 passes through two vertical edges of the cube (four vertices
  // exactly on the plane): the section is a 10 × 10√2 rectangle.
  const Mesh cube = makeBox({0, 0, 0}, {10, 10, 10});
  const PlaneCut cut = cutByPlane(cube, {{10, 0, 0}, {1, 1, 0}}, true);
  ASSERT_EQ(cut.sections.size(), 1u);
  EXPECT_NEAR(cut.sections[0].length, 20 + 20 * std::sqrt(2.0), 1e-9);
  const MeshReport r = validateMesh(cut.kept);
  EXPECT_TRUE(r.valid()) << r.describe();
  EXPECT_NEAR(r.volume, 500, 1e-9);
  // The other half, cut with the reversed normal.
  const PlaneCut other = cutByPlane(cube, {{10, 0, 0}, {-1, -1, 0}}, true);
  EXPECT_NEAR(validateMesh(other.kept).volume, 500, 1e-9);
  EXPECT_TRUE(validateMesh(other.kept).valid());
}

TEST(PlaneCut, PlaneAlongAFaceAndMissingPlanes) {
  const Mesh cube = makeBox({0, 0, 0}, {1, 1, 1});
  // Entirely below: unchanged, no section.
  PlaneCut cut = cutByPlane(cube, {{0, 0, 5}, {0, 0, 1}}, true);
  EXPECT_TRUE(cut.sections.empty());
  EXPECT_EQ(cut.kept.triangles.size(), 12u);
  // Entirely above: nothing kept.
  cut = cutByPlane(cube, {{0, 0, -5}, {0, 0, 1}}, true);
  EXPECT_TRUE(cut.kept.triangles.empty());
  // The plane containing the top face: the top face counts as cut away, the cap replaces it.
  cut = cutByPlane(cube, {{0, 0, 1}, {0, 0, 1}}, true);
  ASSERT_EQ(cut.sections.size(), 1u);
  EXPECT_NEAR(cut.sections[0].length, 4, 1e-12);
  EXPECT_TRUE(validateMesh(cut.kept).valid());
  EXPECT_NEAR(validateMesh(cut.kept).volume, 1, 1e-12);
}

TEST(PlaneCut, TorusGivesTwoLoopsEitherWay) {
  const double R = 10, r = 3;
  const Mesh torus = makeTorus({0, 0, 0}, R, r, 96, 48);
  // Through the axis: two separate discs, each a circle of radius r.
  PlaneCut cut = cutByPlane(torus, {{0, 0.01, 0}, {1, 0.0, 0}}, true);
  ASSERT_EQ(cut.sections.size(), 2u);
  for (const SectionLoop& s : cut.sections) {
    EXPECT_TRUE(s.closed);
    EXPECT_NEAR(s.length, 2 * std::numbers::pi * r, 0.01 * 2 * std::numbers::pi * r);
  }
  MeshReport rep = validateMesh(cut.kept);
  EXPECT_TRUE(rep.valid()) << rep.describe();
  EXPECT_EQ(*rep.genus(), 0);  // half a torus is a bent cylinder: a sphere topologically
  EXPECT_NEAR(rep.volume, validateMesh(torus).volume / 2, 0.01 * rep.volume);
  // Through the equator: two concentric circles, the cap an annulus (outer loop + hole).
  cut = cutByPlane(torus, {{0, 0, 0.01}, {0, 0, 1}}, true);
  ASSERT_EQ(cut.sections.size(), 2u);
  double inner = std::min(cut.sections[0].length, cut.sections[1].length);
  double outer = std::max(cut.sections[0].length, cut.sections[1].length);
  EXPECT_NEAR(inner, 2 * std::numbers::pi * (R - r), 0.01 * inner);
  EXPECT_NEAR(outer, 2 * std::numbers::pi * (R + r), 0.01 * outer);
  rep = validateMesh(cut.kept);
  EXPECT_TRUE(rep.valid()) << rep.describe();
  EXPECT_EQ(*rep.genus(), 1);  // the lower half with its annulus cap is still a torus
}

TEST(PlaneCut, LabelsFollowAndCapNeedsClosedMesh) {
  Mesh cube = makeBox({0, 0, 0}, {1, 1, 1});
  cube.labels.assign(8, 21);
  PlaneCut cut = cutByPlane(cube, {{0, 0, 0.5}, {0, 0, 1}}, true);
  ASSERT_EQ(cut.kept.labels.size(), cut.kept.vertices.size());
  for (int32_t l : cut.kept.labels) EXPECT_EQ(l, 21);
  Mesh open = makeBox({0, 0, 0}, {1, 1, 1});
  open.triangles.erase(open.triangles.begin() + 8, open.triangles.begin() + 10);  // the x = 0 face
  cut = cutByPlane(open, {{0, 0, 0.5}, {0, 0, 1}}, false);
  ASSERT_EQ(cut.sections.size(), 1u);
  EXPECT_FALSE(cut.sections[0].closed);
  EXPECT_NEAR(cut.sections[0].length, 3, 1e-12);
  EXPECT_THROW(cutByPlane(open, {{0, 0, 0.5}, {0, 0, 1}}, true), Error);
}

}  // namespace
}  // namespace divitor
