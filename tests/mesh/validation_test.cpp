#include "core/mesh/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/mesh/components.h"
#include "core/mesh/orientation.h"
#include "core/mesh/primitives.h"
#include "core/mesh/self_intersections.h"
#include "core/mesh/triangle_intersection.h"
#include "core/mesh/weld.h"

namespace divitor {
namespace {

TEST(Validation, ClosedShapesHaveTheirGenus) {
  struct Case {
    const char* name;
    Mesh mesh;
    int64_t genus;
    double volume;
  };
  const Case cases[] = {
      {"box", makeBox({0, 0, 0}, {2, 3, 4}), 0, 24},
      {"sphere", makeUvSphere({1, 2, 3}, 5, 32, 64), 0, 4.0 / 3.0 * std::numbers::pi * 125},
      {"torus", makeTorus({0, 0, 0}, 10, 3, 64, 32), 1, 2 * std::numbers::pi * std::numbers::pi * 10 * 9},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const MeshReport r = validateMesh(c.mesh);
    EXPECT_TRUE(r.closed());
    EXPECT_TRUE(r.manifold());
    EXPECT_TRUE(r.consistentlyOriented());
    EXPECT_EQ(r.degenerateFaces, 0u);
    ASSERT_TRUE(r.selfIntersectingPairs.has_value());
    EXPECT_EQ(*r.selfIntersectingPairs, 0u);
    EXPECT_EQ(r.components, 1u);
    ASSERT_TRUE(r.genus().has_value());
    EXPECT_EQ(*r.genus(), c.genus);
    EXPECT_EQ(r.eulerCharacteristic, 2 - 2 * c.genus);
    EXPECT_NEAR(r.volume, c.volume, 0.01 * c.volume);  // inscribed polyhedra: within 1 %
    EXPECT_TRUE(r.valid());
  }
}

TEST(Validation, TwoComponentsAddGenera) {
  Mesh m = makeTorus({0, 0, 0}, 10, 3, 24, 12);
  const Mesh box = makeBox({30, 0, 0}, {31, 1, 1});
  const auto base = static_cast<uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), box.vertices.begin(), box.vertices.end());
  for (Triangle t : box.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const MeshReport r = validateMesh(m);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.eulerCharacteristic, 2);
  EXPECT_EQ(*r.genus(), 1);
  EXPECT_EQ(splitComponents(m).size(), 2u);
  EXPECT_EQ(splitComponents(m)[1].triangles.size(), 12u);
}

TEST(Validation, OpenMeshIsNotClosed) {
  Mesh m = makeUvSphere({0, 0, 0}, 1, 8, 16);
  m.triangles.pop_back();
  const MeshReport r = validateMesh(m);
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.boundaryEdges, 3u);
  EXPECT_TRUE(r.manifold());
  EXPECT_FALSE(r.genus().has_value());
  EXPECT_FALSE(r.valid());
}

TEST(Validation, NonManifoldEdgeAndVertex) {
  // Three faces on one edge.
  Mesh fin = makeBox({0, 0, 0}, {1, 1, 1});
  fin.vertices.push_back({0.5, 0.5, 3});
  fin.triangles.push_back({4, 5, 8});  // shares edge 4-5 with the box's top and y=0 faces
  MeshReport r = validateMesh(fin);
  EXPECT_GE(r.nonManifoldEdges, 1u);
  EXPECT_FALSE(r.manifold());
  EXPECT_FALSE(r.closed());

  // Two boxes touching at one corner vertex (shared index): a non-manifold vertex.
  Mesh bowtie = makeBox({0, 0, 0}, {1, 1, 1});
  const Mesh other = makeBox({1, 1, 1}, {2, 2, 2});
  const auto base = static_cast<uint32_t>(bowtie.vertices.size());
  bowtie.vertices.insert(bowtie.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (Triangle t : other.triangles) {
    for (uint32_t& i : t) i = (i == 0) ? 7 : i + base;  // other's corner 0 is the first box's corner 7
    bowtie.triangles.push_back(t);
  }
  removeUnusedVertices(bowtie);
  r = validateMesh(bowtie);
  EXPECT_EQ(r.nonManifoldEdges, 0u);
  EXPECT_EQ(r.nonManifoldVertices, 1u);
  EXPECT_TRUE(r.closed());
  EXPECT_FALSE(r.manifold());
}

TEST(Validation, DegenerateFacesAndBadIndices) {
  Mesh m = makeBox({0, 0, 0}, {1, 1, 1});
  m.vertices.push_back({0.5, 0, 0});      // on the edge 0-1
  m.triangles.push_back({0, 8, 1});      // collinear corners
  m.triangles.push_back({2, 2, 3});      // repeated index
  m.triangles.push_back({0, 1, 99});     // out of range
  const MeshReport r = validateMesh(m);
  EXPECT_EQ(r.degenerateFaces, 2u);
  EXPECT_EQ(r.invalidIndices, 1u);
  EXPECT_FALSE(r.valid());
}

TEST(Validation, SelfIntersectionsAreFound) {
  // Two interpenetrating boxes in one mesh.
  Mesh m = makeBox({0, 0, 0}, {2, 2, 2});
  const Mesh other = makeBox({1, 1, 1}, {3, 3, 3});
  const auto base = static_cast<uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (Triangle t : other.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  MeshReport r = validateMesh(m);
  ASSERT_TRUE(r.selfIntersectingPairs);
  EXPECT_GT(*r.selfIntersectingPairs, 0u);
  EXPECT_FALSE(r.valid());

  // A sphere with one vertex pushed through the opposite side.
  Mesh dented = makeUvSphere({0, 0, 0}, 1, 12, 24);
  dented.vertices[0] = {0, 0, -1.5};
  r = validateMesh(dented);
  EXPECT_GT(*r.selfIntersectingPairs, 0u);

  // Disjoint boxes do not intersect; boxes touching face to face do.
  Mesh apart = makeBox({0, 0, 0}, {1, 1, 1});
  const Mesh far = makeBox({1.5, 0, 0}, {2, 1, 1});
  const auto b2 = static_cast<uint32_t>(apart.vertices.size());
  apart.vertices.insert(apart.vertices.end(), far.vertices.begin(), far.vertices.end());
  for (Triangle t : far.triangles) apart.triangles.push_back({t[0] + b2, t[1] + b2, t[2] + b2});
  EXPECT_EQ(findSelfIntersections(apart).pairs.size(), 0u);
  for (Vec3& v : apart.vertices)
    if (v.x == 1.5) v.x = 1.0;
  EXPECT_GT(findSelfIntersections(apart).pairs.size(), 0u);
}

TEST(TriangleIntersection, ExactCases) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  EXPECT_TRUE(trianglesIntersect(a, b, c, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.3, 1}));
  EXPECT_FALSE(trianglesIntersect(a, b, c, {2, 2, -1}, {2, 2, 1}, {3, 3, 1}));
  // Touching at a single point (a vertex on the face) counts.
  EXPECT_TRUE(trianglesIntersect(a, b, c, {0.25, 0.25, 0}, {0.25, 0.25, 1}, {1, 1, 1}));
  // Coplanar overlapping and coplanar apart.
  EXPECT_TRUE(trianglesIntersect(a, b, c, {0.1, 0.1, 0}, {2, 0.1, 0}, {0.1, 2, 0}));
  EXPECT_FALSE(trianglesIntersect(a, b, c, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}));
  // Shared edge: a fold is an overlap, a hinge is not.
  EXPECT_TRUE(trianglesSharingEdgeOverlap(a, b, c, {0.5, 0.5, 0}));
  EXPECT_FALSE(trianglesSharingEdgeOverlap(a, b, c, {0.5, -0.5, 0}));
  EXPECT_FALSE(trianglesSharingEdgeOverlap(a, b, c, {0.5, 0.5, 1}));
  // Shared vertex: fan neighbours do not overlap, a face folded into the other does.
  EXPECT_FALSE(trianglesSharingVertexOverlap(a, b, c, {-1, 0, 0}, {0, -1, 0}));
  EXPECT_TRUE(trianglesSharingVertexOverlap(a, b, c, {0.5, 0.2, 0.1}, {0.5, 0.2, -0.1}));
  // Regression: a coplanar sliver whose rounded normal is exactly zero (from a torus cap)
  // beside a face sharing its corner v; they touch only at v.
  const Vec3 v{5.8208322600939768, 3.8893557711063069, 0.01}, s1{5.5539933732902336, 4.2617290063819002, 0.01},
      s2{5.5608321584029463, 4.2521854928098008, 0.01}, f1{6.0627454495295714, 3.5003277173140757, 0.01},
      f2{6.4805505562428465, 11.267983401881631, 0.01};
  EXPECT_FALSE(trianglesSharingVertexOverlap(v, s1, s2, f1, f2));
  EXPECT_FALSE(trianglesSharingVertexOverlap(v, f1, f2, s1, s2));
  // Nearly coplanar configurations decided exactly.
  const double tiny = 1e-300;
  EXPECT_FALSE(trianglesIntersect(a, b, c, {0.1, 0.1, tiny}, {0.6, 0.1, tiny}, {0.1, 0.6, tiny}));
  EXPECT_TRUE(trianglesIntersect(a, b, c, {0.1, 0.1, -tiny}, {0.6, 0.1, tiny}, {0.1, 0.6, tiny}));
}

TEST(Weld, ExactAndTolerance) {
  // A box as a triangle soup (3 vertices per face).
  const Mesh box = makeBox({0, 0, 0}, {1, 1, 1});
  Mesh soup;
  for (const Triangle& t : box.triangles) {
    const auto base = static_cast<uint32_t>(soup.vertices.size());
    for (uint32_t i : t) soup.vertices.push_back(box.vertices[i]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  EXPECT_FALSE(validateMesh(soup).closed());
  Mesh exact = soup;
  const WeldStatistics s = cleanMesh(exact);
  EXPECT_EQ(exact.vertices.size(), 8u);
  EXPECT_EQ(s.mergedVertices, 36u - 8u);
  EXPECT_TRUE(validateMesh(exact).valid());

  Mesh jittered = soup;
  for (size_t i = 0; i < jittered.vertices.size(); ++i) jittered.vertices[i].x += 1e-5 * static_cast<double>(i % 3);
  Mesh noTolerance = jittered;
  cleanMesh(noTolerance);
  EXPECT_GT(noTolerance.vertices.size(), 8u);
  cleanMesh(jittered, 1e-3);
  EXPECT_EQ(jittered.vertices.size(), 8u);
  EXPECT_TRUE(validateMesh(jittered).valid());
}

TEST(Weld, DegenerateAndDuplicateFacesRemoved) {
  Mesh m = makeBox({0, 0, 0}, {1, 1, 1});
  m.triangles.push_back(m.triangles[3]);
  m.triangles.push_back({m.triangles[5][2], m.triangles[5][1], m.triangles[5][0]});  // same vertices, flipped
  m.triangles.push_back({1, 1, 2});
  m.vertices.push_back({0.5, 0, 0});
  m.triangles.push_back({0, 8, 1});
  const WeldStatistics s = cleanMesh(m);
  EXPECT_EQ(s.duplicateFaces, 2u);
  EXPECT_EQ(s.degenerateFaces, 2u);
  EXPECT_EQ(s.unusedVertices, 1u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(validateMesh(m).valid());
}

TEST(Weld, LabelsFollowVertices) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}};
  m.labels = {11, 12, 13, 12, 14};
  m.triangles = {{0, 1, 2}, {3, 4, 2}};
  cleanMesh(m);
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.labels, (std::vector<int32_t>{11, 12, 13, 14}));
  EXPECT_EQ(m.triangles[1], (Triangle{1, 3, 2}));
}

TEST(Orientation, OneFlippedFaceIsRepaired) {
  Mesh m = makeUvSphere({0, 0, 0}, 2, 10, 20);
  const Mesh original = m;
  std::swap(m.triangles[37][1], m.triangles[37][2]);
  EXPECT_FALSE(validateMesh(m).consistentlyOriented());
  const OrientationResult r = orientOutward(m);
  EXPECT_EQ(r.flippedFaces, 1u);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(m.triangles, original.triangles);
  EXPECT_TRUE(validateMesh(m).valid());
}

TEST(Orientation, InsideOutComponentIsTurnedOutward) {
  Mesh m = makeTorus({0, 0, 0}, 5, 1, 20, 10);
  for (Triangle& t : m.triangles) std::swap(t[0], t[1]);
  EXPECT_LT(signedVolume(m), 0);
  Mesh seedRight = m;
  const OrientationResult r = orientOutward(m);
  EXPECT_EQ(r.flippedComponents, 1u);
  EXPECT_EQ(r.flippedFaces, m.triangles.size());
  EXPECT_GT(signedVolume(m), 0);
  EXPECT_TRUE(validateMesh(m).valid());
  // Only the seed face right: every other face is flipped to follow it, none as a component.
  std::swap(seedRight.triangles[0][0], seedRight.triangles[0][1]);
  const OrientationResult r2 = orientOutward(seedRight);
  EXPECT_EQ(r2.flippedComponents, 0u);
  EXPECT_EQ(r2.flippedFaces, seedRight.triangles.size() - 1);
  EXPECT_TRUE(validateMesh(seedRight).valid());
}

TEST(Orientation, MoebiusBandIsNotOrientable) {
  Mesh m;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    const double h = 0.5;
    for (double s : {-h, h}) {
      const double w = s * std::cos(u / 2);
      m.vertices.push_back({(3 + w) * std::cos(u), (3 + w) * std::sin(u), s * std::sin(u / 2)});
    }
  }
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t a = 2 * i, b = 2 * i + 1;
    uint32_t c = 2 * ((i + 1) % n), d = c + 1;
    if (i == n - 1) std::swap(c, d);  // the half twist
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({b, c, d});
  }
  EXPECT_FALSE(orientOutward(m).orientable);
}

}  // namespace
}  // namespace divitor
