#include "core/mesh/surface_distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error/error.h"
#include "core/mesh/aabb_tree.h"
#include "core/mesh/closest_point.h"
#include "core/mesh/primitives.h"
#include "core/mesh/surface_sampling.h"

namespace divitor {
namespace {

// Points uniformly on the true sphere, with outward normals.
PointCloud analyticSphere(Vec3 c, double r, size_t n) {
  PointCloud pc;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 u = normalized(Vec3{g(rng), g(rng), g(rng)});
    pc.points.push_back(c + u * r);
    pc.normals.push_back(u);
  }
  return pc;
}

// The largest gap between an inscribed polyhedron and its sphere: r − (distance from
// the centre to the face plane), maximised over faces.
double largestSagitta(const Mesh& m, Vec3 c, double r) {
  double worst = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3 n = normalized(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]));
    worst = std::max(worst, r - std::abs(dot(m.vertices[t[0]] - c, n)));
  }
  return worst;
}

TEST(ClosestPoint, VoronoiRegions) {
  const Vec3 a{0, 0, 0}, b{2, 0, 0}, c{0, 2, 0};
  EXPECT_EQ(closestPointOnTriangle({0.5, 0.5, 3}, a, b, c), (Vec3{0.5, 0.5, 0}));  // face
  EXPECT_EQ(closestPointOnTriangle({-1, -1, 1}, a, b, c), a);                      // vertex
  EXPECT_EQ(closestPointOnTriangle({3, -1, 0}, a, b, c), b);
  EXPECT_EQ(closestPointOnTriangle({1, -2, 0}, a, b, c), (Vec3{1, 0, 0}));         // edge ab
  const Vec3 q = closestPointOnTriangle({2, 2, 0}, a, b, c);                        // edge bc
  EXPECT_NEAR(q.x, 1, 1e-15);
  EXPECT_NEAR(q.y, 1, 1e-15);
  EXPECT_EQ(closestPointOnTriangle({5, 5, 5}, a, a, a), a);                        // a point
  const Vec3 s = closestPointOnTriangle({1, 1, 0}, a, b, {4, 0, 0});               // a segment
  EXPECT_NEAR(s.x, 1, 1e-15);
  EXPECT_NEAR(s.y, 0, 1e-15);
}

TEST(AabbTree, MatchesBruteForce) {
  const Mesh m = makeTorus({1, 2, 3}, 8, 3, 24, 12);
  const AabbTree tree(m);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-15, 15);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    double best = INFINITY;
    for (const Triangle& t : m.triangles) {
      const Vec3 q = closestPointOnTriangle(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
      best = std::min(best, norm(p - q));
    }
    EXPECT_DOUBLE_EQ(tree.closest(p).distance, best);
  }
  const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {5, 5, 5}};
  const AabbTree points(pts);
  EXPECT_EQ(points.closest({4, 4, 4.5}).primitive, 2u);
  EXPECT_DOUBLE_EQ(points.closest({0.75, 0, 0}).distance, 0.25);
}

TEST(SurfaceDistance, SphereMeshAgainstItsAnalyticSample) {
  const Vec3 c{5, -2, 1};
  const double r = 10;
  const PointCloud truth = analyticSphere(c, r, 100000);
  double previousMean = 0;
  for (int level : {1, 2}) {
    const Mesh m = makeUvSphere(c, r, 16 * level, 32 * level);
    const double bound = largestSagitta(m, c, r);
    const SurfaceDistance d = surfaceDistance(m, truth, {100000, 7});
    SCOPED_TRACE(level);
    // Every true point lies outside the inscribed mesh by at most the largest sagitta,
    // and the densest samples find most of it.
    EXPECT_LE(d.bToA.max, bound * (1 + 1e-9));
    EXPECT_GE(d.bToA.max, 0.8 * bound);
    EXPECT_GT(d.bToA.mean, 0.2 * bound);
    EXPECT_LT(d.bToA.mean, 0.6 * bound);
    EXPECT_LE(d.bToA.p95, d.bToA.max);
    EXPECT_GE(d.bToA.p95, d.bToA.mean);
    // Mesh samples to the sample's tangent planes: the same gap seen from the other side.
    EXPECT_LE(d.aToB.max, bound * 1.05);
    EXPECT_NEAR(d.aToB.mean, d.bToA.mean, 0.35 * d.bToA.mean);
    EXPECT_EQ(d.symmetric.samples, d.aToB.samples + d.bToA.samples);
    EXPECT_EQ(d.symmetric.max, std::max(d.aToB.max, d.bToA.max));
    // The chord error falls with the square of the step: halving it quarters the error.
    if (level == 2) {
      EXPECT_GT(previousMean / d.bToA.mean, 3.2);
      EXPECT_LT(previousMean / d.bToA.mean, 4.8);
    }
    previousMean = d.bToA.mean;
  }
}

TEST(SurfaceDistance, IdenticalAndOffsetMeshes) {
  const Mesh a = makeBox({0, 0, 0}, {10, 10, 10});
  SurfaceDistance d = surfaceDistance(a, a, {20000, 1});
  EXPECT_LT(d.symmetric.max, 1e-12);
  // A box grown by 0.5 mm on every side: every point of either is 0.5 mm from the other
  // except near edges and corners (the grown box's corners are sqrt(3)·0.5 away).
  const Mesh b = makeBox({-0.5, -0.5, -0.5}, {10.5, 10.5, 10.5});
  d = surfaceDistance(a, b, {20000, 1});
  EXPECT_NEAR(d.aToB.mean, 0.5, 1e-9);
  EXPECT_NEAR(d.aToB.max, 0.5, 1e-9);
  EXPECT_GE(d.bToA.mean, 0.5);
  EXPECT_LT(d.bToA.mean, 0.56);
  EXPECT_LE(d.bToA.max, 0.5 * std::sqrt(3.0) + 1e-9);
  EXPECT_NEAR(d.symmetric.p95, 0.5, 0.1);
}

TEST(SurfaceDistance, Statistics) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const DistanceStatistics s = summarizeDistances(v);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_DOUBLE_EQ(s.p95, 95);
  EXPECT_DOUBLE_EQ(s.p99, 99);
  EXPECT_DOUBLE_EQ(s.max, 100);
  EXPECT_EQ(s.samples, 100u);
  // In any order: 1000 values, the largest first.
  std::vector<double> w;
  for (int i = 1000; i >= 1; --i) w.push_back(i);
  const DistanceStatistics t = summarizeDistances(w);
  EXPECT_DOUBLE_EQ(t.p95, 950);
  EXPECT_DOUBLE_EQ(t.p99, 990);
  EXPECT_DOUBLE_EQ(t.max, 1000);
  EXPECT_THROW(surfaceDistance(Mesh{}, makeBox({0, 0, 0}, {1, 1, 1})), Error);
}

TEST(SurfaceSampling, UniformByArea) {
  // A box 1 × 1 × 8: the four long faces hold 32 of the 34 mm².
  const Mesh m = makeBox({0, 0, 0}, {1, 1, 8});
  const PointCloud s = sampleSurface(m, 34000, 5);
  size_t onEnds = 0;
  for (const Vec3& p : s.points) onEnds += (p.z < 1e-9 || p.z > 8 - 1e-9);
  EXPECT_NEAR(static_cast<double>(onEnds), 2000, 200);
  EXPECT_EQ(sampleSurface(m, 10, 5).points, sampleSurface(m, 10, 5).points);
}

}  // namespace
}  // namespace divitor
