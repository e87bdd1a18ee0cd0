// The mesh voxeliser on closed analytic meshes: the occupancy integrates to the mesh's
// volume, the half-way iso-surface lies on the faces, overlapping solids make a union,
// rays through shared edges and vertices count once, blur keeps the mass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "core/mesh/primitives.h"
#include "core/phantom/crown_cast.h"
#include "core/phantom/mesh_voxeliser.h"

namespace divitor::phantom {
namespace {

AxialGrid gridAround(Vec3 lo, Vec3 hi, double h, double s, int margin = 2) {
  AxialGrid g;
  g.pixelSpacing = h;
  g.sliceSpacing = s;
  g.origin = {lo.x - margin * h, lo.y - margin * h, lo.z - margin * s};
  g.size = {static_cast<int>(std::ceil((hi.x - lo.x) / h)) + 2 * margin + 1,
            static_cast<int>(std::ceil((hi.y - lo.y) / h)) + 2 * margin + 1,
            static_cast<int>(std::ceil((hi.z - lo.z) / s)) + 2 * margin + 1};
  return g;
}

double occupiedVolume(const Occupancy& o, const AxialGrid& g) {
  const double sum = std::accumulate(o.fraction.begin(), o.fraction.end(), 0.0);
  return sum * g.pixelSpacing * g.pixelSpacing * g.sliceSpacing;
}

float fractionAt(const Occupancy& o, const AxialGrid& g, int i, int j, int k) {
  return o.fraction[(static_cast<size_t>(k) * static_cast<size_t>(g.size[1]) + static_cast<size_t>(j)) *
                        static_cast<size_t>(g.size[0]) + static_cast<size_t>(i)];
}

TEST(MeshVoxeliser, SphereVolumeMatchesTheMesh) {
  const Vec3 c{0.137, -0.291, 0.05};
  const Mesh sphere = makeUvSphere(c, 5.0, 96, 192);
  const double exact = signedVolume(sphere);
  EXPECT_NEAR(exact, 4.0 / 3 * std::numbers::pi * 125, 0.01 * 4.0 / 3 * std::numbers::pi * 125);  // the inscribed polyhedron
  for (const auto& [h, s] : {std::pair{0.4, 0.4}, std::pair{0.3, 0.9}}) {
    const AxialGrid g = gridAround(c - Vec3{5, 5, 5}, c + Vec3{5, 5, 5}, h, s);
    const Occupancy o = meshOccupancy(g, {&sphere}, 16, 2);
    EXPECT_EQ(o.unbalancedRays, 0u);
    EXPECT_NEAR(occupiedVolume(o, g), exact, 0.001 * exact) << "h " << h << " s " << s;
    for (float f : o.fraction) {
      ASSERT_GE(f, 0.0f);
      ASSERT_LE(f, 1.0f + 1e-5f);
    }
  }
}

TEST(MeshVoxeliser, HalfWayIsoSurfaceLiesOnTheFaces) {
  // A box off the lattice: along z the fraction is exact, across it 16 rays give 1/16 steps.
  const Vec3 lo{-3.13, -2.071, -1.377}, hi{2.9, 3.333, 2.519};
  const Mesh box = makeBox(lo, hi);
  const AxialGrid g = gridAround(lo, hi, 0.4, 0.4);
  const Occupancy o = meshOccupancy(g, {&box}, 16, 2);
  const double exact = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
  EXPECT_NEAR(occupiedVolume(o, g), exact, 0.002 * exact);
  // The voxel a face crosses holds the fraction of it on the inner side: exactly along
  // z (the rays integrate it), to 1/16 across (16 rays, each at its own offset).
  auto index = [&](int axis, double at) {
    const double step = axis == 2 ? g.sliceSpacing : g.pixelSpacing;
    return static_cast<int>(std::floor((at - g.origin[axis]) / step + 0.5));
  };
  const int mid[3] = {index(0, 0), index(1, 0), index(2, 0)};
  for (int axis = 0; axis < 3; ++axis) {
    const double step = axis == 2 ? g.sliceSpacing : g.pixelSpacing;
    const double tolerance = axis == 2 ? 1e-5 : 1.0 / 16 + 1e-6;
    for (const bool upper : {false, true}) {
      const double face = upper ? hi[axis] : lo[axis];
      int at[3] = {mid[0], mid[1], mid[2]};
      at[axis] = index(axis, face);
      const double centre = g.origin[axis] + at[axis] * step;
      const double expected = upper ? (face - (centre - step / 2)) / step : ((centre + step / 2) - face) / step;
      EXPECT_NEAR(fractionAt(o, g, at[0], at[1], at[2]), expected, tolerance) << "axis " << axis << " upper " << upper;
      // The half-way crossing, linear between voxel centres, is within an eighth of a voxel.
      const int before = at[axis] - 1;
      int p[3] = {at[0], at[1], at[2]}, q[3] = {at[0], at[1], at[2]};
      p[axis] = before;
      q[axis] = before + 1;
      double a = fractionAt(o, g, p[0], p[1], p[2]), b = fractionAt(o, g, q[0], q[1], q[2]);
      if ((a - 0.5) * (b - 0.5) > 0) {  // the crossing is on the other side of the face's voxel
        p[axis] += 1, q[axis] += 1;
        a = fractionAt(o, g, p[0], p[1], p[2]);
        b = fractionAt(o, g, q[0], q[1], q[2]);
      }
      ASSERT_LE((a - 0.5) * (b - 0.5), 0) << "axis " << axis;
      const double iso = g.origin[axis] + (p[axis] + (a - 0.5) / (a - b)) * step;
      EXPECT_NEAR(iso, face, step / 8 + tolerance * step) << "axis " << axis << " upper " << upper;
    }
  }
}

TEST(MeshVoxeliser, OverlappingSolidsAreOneUnion) {
  const Mesh a = makeBox({0, 0, 0}, {4, 4, 4}), b = makeBox({2.05, 1.1, 0.7}, {6.3, 5.2, 3.1});
  const AxialGrid g = gridAround({0, 0, 0}, {6.3, 5.2, 4}, 0.4, 0.4);
  const Occupancy o = meshOccupancy(g, {&a, &b}, 16, 1);
  const double overlap = (4 - 2.05) * (4 - 1.1) * (3.1 - 0.7);
  const double expected = 64 + 4.25 * 4.1 * 2.4 - overlap;
  EXPECT_NEAR(occupiedVolume(o, g), expected, 0.002 * expected);
}

TEST(MeshVoxeliser, RaysThroughSharedEdgesAndVerticesCountOnce) {
  // Corners on voxel centres and rays = 1 (through the centres): every ray on a box's
  // edge or vertex, and the box's faces' diagonals, lie on rays.
  const Mesh box = makeBox({-2, -2, -2}, {2, 2, 2});
  AxialGrid g;
  g.pixelSpacing = g.sliceSpacing = 0.5;
  g.origin = {-4, -4, -4};
  g.size = {17, 17, 17};
  const Occupancy o = meshOccupancy(g, {&box}, 1, 1);
  EXPECT_EQ(o.unbalancedRays, 0u);
  // A ray is inside when it passes the closed box's interior or, on its boundary, by the
  // symbolic perturbation: 8 x 8 columns of the 9 x 9 that touch it.
  EXPECT_NEAR(occupiedVolume(o, g), 8 * 8 * 0.25 * 4, 1e-9);
  // The box turned 45 degrees about z and scaled by sqrt 2: its vertices and edges run
  // through ray lines.
  Mesh turned = box;
  for (Vec3& v : turned.vertices) v = {v.x - v.y, v.x + v.y, v.z};
  g.origin = {-5, -5, -4};
  g.size = {21, 21, 17};
  const Occupancy t = meshOccupancy(g, {&turned}, 1, 1);
  EXPECT_EQ(t.unbalancedRays, 0u);
  EXPECT_NEAR(occupiedVolume(t, g), 32 * 4, 0.1 * 32 * 4);
}

TEST(MeshVoxeliser, PointWindingAndBlurKeepsMass) {
  const Mesh sphere = makeUvSphere({0, 0, 0}, 3.0, 32, 64);
  const ZRayCaster caster({&sphere}, {-4, -4}, 0.5, {16, 16});
  EXPECT_EQ(caster.winding({0.1, 0.2, 0.3}, 0), 1);
  EXPECT_EQ(caster.winding({0.1, 0.2, 3.5}, 0), 0);
  EXPECT_EQ(caster.winding({2.9, 0.0, 0.0}, 0), 1);
  EXPECT_EQ(caster.winding({3.1, 0.0, 0.0}, 0), 0);

  const AxialGrid g = gridAround({-3, -3, -3}, {3, 3, 3}, 0.4, 0.4, 8);
  Occupancy o = meshOccupancy(g, {&sphere}, 16, 1);
  const double before = std::accumulate(o.fraction.begin(), o.fraction.end(), 0.0);
  gaussianBlur(o.fraction, g.size, {1.5, 1.5, 1.0});
  const double after = std::accumulate(o.fraction.begin(), o.fraction.end(), 0.0);
  EXPECT_NEAR(after, before, 1e-4 * before);  // the grid's margin holds the spread
}

TEST(MeshVoxeliser, VolumeCarriesHuSpacingAndNoise) {
  const Mesh box = makeBox({-4, -4, -4}, {4, 4, 4});
  const AxialGrid g = gridAround({-4, -4, -4}, {4, 4, 4}, 0.4, 0.8);
  MeshVoxeliseOptions options;
  options.noiseSigma = 0;
  const Volume v = voxeliseMeshes(g, {&box}, options);
  EXPECT_EQ(v.spacing, (Vec3{0.4, 0.4, 0.8}));
  EXPECT_EQ(v.at(g.size[0] / 2, g.size[1] / 2, g.size[2] / 2), 1800);
  EXPECT_EQ(v.at(0, 0, 0), -1000);
  options.noiseSigma = 25;
  const Volume noisy = voxeliseMeshes(g, {&box}, options);
  double sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < v.hu.size(); ++i)
    if (v.hu[i] == 1800) sq += std::pow(noisy.hu[i] - v.hu[i], 2), ++n;  // air's lower tail is clamped at -1024
  ASSERT_GT(n, 1000u);
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(n)), 25, 1.0);
}

}  // namespace
}  // namespace divitor::phantom
