#pragma once
// Casts with steps and gaps between their layers, built from core/phantom's analytic
// solids and voxelised like the scanner (partial volume, noise): a horseshoe base with a
// narrower alveolar ridge standing on it and crowns on the ridge, a wide slab under a
// narrow one, and two slabs side by side under (or over) a bridge across their gap. The
// true surface comes from the solids, not from the voxels (core/phantom/true_surface.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/mesh/surface_distance.h"
#include "core/phantom/true_surface.h"
#include "core/phantom/voxeliser.h"

namespace divitor::testshapes {

enum class StepShape {
  Horseshoe,    // base 10 mm, ridge (ridgeHeight, halfWidth 8 − stepWidth), 14 crowns on it
  OffsetRidge,  // as Horseshoe, the ridge's curve moved towards the palate: steps of every width
  RectStep,     // a straight slab 8 mm, a narrower one (stepWidth less on each side) on it
  GapBelow,     // two bars with a gap of stepWidth, a bridge across both on them
  GapAbove,     // a bridge, two bars with a gap of stepWidth standing on it
};

struct StepCase {
  StepShape shape = StepShape::Horseshoe;
  double voxel = 0.5;        // mm, isotropic
  double ridgeHeight = 7;    // mm (Horseshoe, OffsetRidge; the upper slab's height otherwise)
  double stepWidth = 3;      // mm
  double phase = 0.3;        // of a voxel: where the faces fall between slices
  std::string name() const {
    const char* shapes[] = {"horseshoe", "offset-ridge", "rect-step", "gap-below", "gap-above"};
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s-v%.1f-h%g-w%g-p%.2f", shapes[static_cast<int>(shape)], voxel, ridgeHeight,
                  stepWidth, phase);
    return buf;
  }
};

// Nearly straight slabs: Parabola::nearestX divides by c (c = 0 is not a straight band).
constexpr double kFlat = 0.004;

inline phantom::ArchBand bandOf(phantom::Parabola curve, double halfWidth, double zLow, double zHigh) {
  return phantom::ArchBand{curve, halfWidth, zLow, zHigh};
}

// Arc length of the parabola from its apex to x.
inline double arcLength(const phantom::Parabola& c, double x) {
  const int n = 400;
  double s = 0;
  for (int i = 0; i < n; ++i) s += norm(c.at(x * (i + 1) / n) - c.at(x * i / n));
  return s;
}

inline double xAtArc(const phantom::Parabola& c, double s) {
  double lo = 0, hi = 100;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (arcLength(c, mid) < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The cast of a case, in its own frame (z up, the base's bottom at z = 0). The needle is
// a thin rod buried in the base (the phantom's cast needs one; it has no surface here).
inline phantom::CastModel steppedCast(const StepCase& k) {
  phantom::CastModel cast;
  const auto buried = [&](Vec2 at, double z) { cast.mark.needle = phantom::Cylinder{{at.x, at.y, z - 0.5}, {0, 0, 1}, 0.2, 1.0}; };
  switch (k.shape) {
    case StepShape::Horseshoe:
    case StepShape::OffsetRidge: {
      constexpr double kBase = 10, kHalf = 8;
      // Crowns 1.2 mm apart (diastemas): a contact's V-notch is narrower than a voxel to
      // its bottom and no volume resolves it, whatever the surface.
      constexpr double kGap = 1.2;
      const double md[] = {4.25, 3.25, 3.75, 3.5, 3.5, 5.0, 4.5};  // mesiodistal semi-axes, incisor to molar
      phantom::Parabola curve{0, 0.05, 0};
      double arch = 0;
      for (const double a : md) arch += 2 * a + kGap;
      curve.xEnd = xAtArc(curve, arch + 3);
      const phantom::ArchBand base = bandOf(curve, kHalf, 0, kBase);
      cast.base = base;
      cast.plaster.push_back(base);
      const double ridgeHalf = kHalf - k.stepWidth;
      phantom::Parabola ridgeCurve = curve;
      if (k.shape == StepShape::OffsetRidge) ridgeCurve.y0 += 0.9 * k.stepWidth;  // towards the palate at the front
      const double top = kBase + k.ridgeHeight;
      if (k.ridgeHeight > 0) cast.plaster.push_back(bandOf(ridgeCurve, ridgeHalf, kBase - 1, top));
      const double vl = std::min(4.0, (k.ridgeHeight > 0 ? ridgeHalf : kHalf) - 0.5);
      for (const double side : {-1.0, 1.0}) {
        double s = 0;
        for (const double a : md) {
          const double x = side * xAtArc(ridgeCurve, s + a);
          s += 2 * a + kGap;
          const Vec2 c = ridgeCurve.at(x), t = ridgeCurve.tangent(x);
          const double angle = std::atan2(t.y, t.x);
          cast.plaster.push_back(phantom::EllipticColumn{c, angle, a, vl, top - 1, top + 3});
          cast.plaster.push_back(phantom::Ellipsoid{{c.x, c.y, top + 3}, angle, a, vl, 3});
        }
      }
      buried(curve.at(0), kBase / 2);
      break;
    }
    case StepShape::RectStep: {
      const phantom::Parabola wide{0, kFlat, 20};
      const phantom::Parabola narrow{0, kFlat, 20 - k.stepWidth};
      cast.base = bandOf(wide, 10, 0, 8);
      cast.plaster.push_back(cast.base);
      cast.plaster.push_back(bandOf(narrow, 10 - k.stepWidth, 7, 8 + k.ridgeHeight));
      buried({0, 0}, 4);
      break;
    }
    case StepShape::GapBelow:
    case StepShape::GapAbove: {
      const bool below = k.shape == StepShape::GapBelow;
      const double barHalf = 5, bars = below ? 0 : 6, bridge = below ? 6 : 0;
      const double off = barHalf + k.stepWidth / 2;
      cast.base = bandOf({0, kFlat, 15}, 2 * barHalf + k.stepWidth / 2, bridge, bridge + 6);
      cast.plaster.push_back(cast.base);
      for (const double side : {-1.0, 1.0})
        cast.plaster.push_back(bandOf({side * off, kFlat, 15}, barHalf, bars - (below ? 0 : 1), bars + (below ? 7 : k.ridgeHeight)));
      buried({0, 0}, bridge + 3);
      break;
    }
  }
  return cast;
}

// The cast voxelised at the case's voxel size, 3 mm of air around it, its faces at
// `phase` of a voxel between slices.
inline Volume voxelisedCast(const phantom::CastModel& cast, const StepCase& k, uint64_t seed = 1) {
  const phantom::Box3 b = cast.bounds();
  phantom::VoxelGrid grid;
  grid.spacing = k.voxel;
  const double margin = 3;
  grid.origin = {b.lo.x - margin, b.lo.y - margin, b.lo.z - margin - k.phase * k.voxel};
  for (int a = 0; a < 3; ++a)
    grid.size[static_cast<size_t>(a)] = static_cast<int>(std::ceil((b.hi[a] - b.lo[a] + 2 * margin) / k.voxel)) + 2;
  phantom::VoxeliseOptions options;
  options.seed = seed;
  options.threads = 2;
  return phantom::voxelise(grid, {phantom::PlacedCast{cast, {}}}, options);
}

struct OneWay {
  double mean = 0, p99 = 0, max = 0;
};

inline OneWay summary(std::vector<double> d) {
  OneWay w;
  if (d.empty()) return w;
  std::sort(d.begin(), d.end());
  double sum = 0;
  for (const double v : d) sum += v;
  w.mean = sum / static_cast<double>(d.size());
  w.p99 = d[std::min(d.size() - 1, static_cast<size_t>(std::ceil(0.99 * static_cast<double>(d.size()))) - 1)];
  w.max = d.back();
  return w;
}

// Area-uniform samples of a mesh (deterministic).
inline std::vector<Vec3> meshSamples(const Mesh& mesh, size_t count, uint64_t seed = 1) {
  std::vector<double> cumulative;
  double total = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    total += 0.5 * norm(cross(b - a, c - a));
    cumulative.push_back(total);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> out;
  if (total <= 0) return out;
  for (size_t i = 0; i < count; ++i) {
    const size_t t = static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin());
    const Triangle& tri = mesh.triangles[std::min(t, mesh.triangles.size() - 1)];
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    const Vec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    out.push_back(a + (b - a) * r1 + (c - a) * r2);
  }
  return out;
}

// Both directions: the mesh's samples to the true surface (tangent planes of its points)
// and the true surface's points to the mesh.
struct TwoWay {
  OneWay meshToTruth, truthToMesh;
};

inline TwoWay twoWayDistance(const Mesh& mesh, const std::vector<phantom::SurfacePoint>& truth) {
  PointCloud cloud;
  for (const auto& p : truth) {
    cloud.points.push_back(p.position);
    cloud.normals.push_back(p.normal);
  }
  TwoWay d;
  d.meshToTruth = summary(distancesToSurface(meshSamples(mesh, 100000), SurfaceData{cloud}));
  d.truthToMesh = summary(distancesToSurface(cloud.points, SurfaceData{mesh}));
  return d;
}

}  // namespace divitor::testshapes
