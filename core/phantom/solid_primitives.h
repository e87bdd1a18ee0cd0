#pragma once
// The solids the plaster phantom is built from, in the occlusal frame (mm). Each gives
//  - bound(p): a conservative signed distance: negative inside, positive outside, and
//    |bound(p)| never more than the true distance to the surface (so a ball of that
//    radius around p is entirely inside or outside: the voxeliser's culling rests on it);
//  - box(): an axis-aligned box holding the solid;
//  - sampleSurface(step): points on its surface about `step` mm apart, outward normals.
#include <memory>
#include <variant>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::phantom {

struct Box3 {
  Vec3 lo{}, hi{};
  bool contains(Vec3 p, double margin) const {
    return p.x >= lo.x - margin && p.x <= hi.x + margin && p.y >= lo.y - margin && p.y <= hi.y + margin &&
           p.z >= lo.z - margin && p.z <= hi.z + margin;
  }
  void extend(const Box3& b);
};

struct SurfacePoint {
  Vec3 position, normal;  // normal: unit, pointing out of the solid
};

// The parabola y = y0 + c·x² (x across the patient, y posterior), restricted to |x| <= xEnd.
struct Parabola {
  double y0 = 0, c = 0.05, xEnd = 30;
  Vec2 at(double x) const { return {x, y0 + c * x * x}; }
  Vec2 tangent(double x) const { return normalized2({1.0, 2 * c * x}); }
  // The point of the segment nearest to q (exact: roots of the cubic of the stationary points).
  double nearestX(Vec2 q) const;
  static Vec2 normalized2(Vec2 v) {
    const double n = norm(v);
    return n > 0 ? v * (1.0 / n) : v;
  }
};

// How the edges of a band's back face (the face it stands on the table with) are formed.
enum class BandEdge { Square, Rounded, Chamfered };

// A vertical cut of a band: the points with normal·(x, y) <= offset stay (normal unit).
struct VerticalCut {
  Vec2 normal;
  double offset = 0;
};

// Horseshoe slab: points within halfWidth of the parabola segment, zLow <= z <= zHigh.
// Its cross-section across the curve (distance rho from it, z) is a rectangle whose two
// back corners (at zHigh when backHigh, else zLow) may be rounded by a radius or cut at
// 45 degrees with legs `edgeSize`; vertical cuts may trim its outline (a lab's trimmed
// art portion: back cut and heel cuts).
struct ArchBand {
  Parabola curve;
  double halfWidth = 8, zLow = 0, zHigh = 12;
  BandEdge edge = BandEdge::Square;
  double edgeSize = 0;  // mm; pre: < halfWidth and < zHigh - zLow
  bool backHigh = false;
  std::vector<VerticalCut> cuts{};
  bool plain() const { return (edge == BandEdge::Square || edgeSize <= 0) && cuts.empty(); }
};

// Vertical elliptic column: footprint ellipse (centre, MD axis at angle `angle` from +x,
// semi-axes a along it and b across), zLow <= z <= zHigh.
struct EllipticColumn {
  Vec2 centre;
  double angle = 0, a = 1, b = 1, zLow = 0, zHigh = 1;
};

// Ellipsoid with a vertical axis, rotated by `angle` about z.
struct Ellipsoid {
  Vec3 centre;
  double angle = 0, a = 1, b = 1, c = 1;
};

// Vertical circular cylinder (a needle), zLow <= z <= zHigh.
struct VerticalCylinder {
  Vec2 centre;
  double radius = 0.5, zLow = 0, zHigh = 1;
};

struct Sphere {
  Vec3 centre;
  double radius = 1;
};

// Circular cylinder along any axis (a leaning needle): from `base` along the unit `axis`
// for `length`.
struct Cylinder {
  Vec3 base;
  Vec3 axis{0, 0, 1};
  double radius = 0.5, length = 1;
  Vec3 end() const { return base + axis * length; }
};

struct Posed;
using Solid = std::variant<ArchBand, EllipticColumn, Ellipsoid, VerticalCylinder, Sphere, Cylinder, Posed>;

// A solid turned rigidly about a pivot (a tipped crown): p = pivot + rotation·(q − pivot)
// for q in the solid. A rigid motion keeps distances, so the solid's bound stays exact.
struct Posed {
  std::shared_ptr<const Solid> solid;
  Vec3 pivot{};
  Mat3 rotation;
};

double bound(const ArchBand& s, Vec3 p);
double bound(const EllipticColumn& s, Vec3 p);
double bound(const Ellipsoid& s, Vec3 p);
double bound(const VerticalCylinder& s, Vec3 p);
double bound(const Sphere& s, Vec3 p);
double bound(const Cylinder& s, Vec3 p);
double bound(const Posed& s, Vec3 p);
double bound(const Solid& s, Vec3 p);

Box3 box(const Solid& s);

// Pre: step > 0. Points are appended to out.
void sampleSurface(const Solid& s, double step, std::vector<SurfacePoint>& out);

}  // namespace divitor::phantom
