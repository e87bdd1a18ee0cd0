#include "core/phantom/solid_primitives.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace divitor::phantom {

namespace {

constexpr double kPi = std::numbers::pi;

// Prism (xy) ∩ slab (z): exact combination of a lower bound in xy and the exact slab distance.
double prismSlab(double dxy, double dz) {
  if (dxy > 0 || dz > 0) {
    const double a = std::max(dxy, 0.0), b = std::max(dz, 0.0);
    return std::sqrt(a * a + b * b);
  }
  return std::max(dxy, dz);
}

double slabDistance(double z, double lo, double hi) { return std::max(lo - z, z - hi); }

Vec2 rotate(Vec2 v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

// Parameters t of points about `step` apart along the ellipse (a cos t, b sin t).
std::vector<double> ellipseParameters(double a, double b, double step) {
  constexpr int kFine = 1024;
  std::vector<double> cumulative(kFine + 1, 0.0);
  for (int i = 1; i <= kFine; ++i) {
    const double t = (i - 0.5) * 2 * kPi / kFine;
    cumulative[i] = cumulative[i - 1] + std::hypot(a * std::sin(t), b * std::cos(t)) * 2 * kPi / kFine;
  }
  const double perimeter = cumulative.back();
  const int count = std::max(3, static_cast<int>(std::lround(perimeter / step)));
  std::vector<double> ts;
  ts.reserve(static_cast<size_t>(count));
  int i = 0;
  for (int k = 0; k < count; ++k) {
    const double s = perimeter * k / count;
    while (i < kFine && cumulative[i + 1] < s) ++i;
    const double span = cumulative[i + 1] - cumulative[i];
    const double f = span > 0 ? (s - cumulative[i]) / span : 0;
    ts.push_back((i + f) * 2 * kPi / kFine);
  }
  return ts;
}

// z values from lo to hi inclusive, about step apart.
std::vector<double> levels(double lo, double hi, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / step)));
  std::vector<double> zs;
  for (int i = 0; i <= n; ++i) zs.push_back(lo + (hi - lo) * i / n);
  return zs;
}

// Points of a planar region (inside(x, y)) on a grid of `step`, at height z, normal ±z.
template <class Inside>
void sampleFace(const Box3& b, double z, double normalZ, double step, Inside inside, std::vector<SurfacePoint>& out) {
  for (double y = b.lo.y + step / 2; y < b.hi.y; y += step)
    for (double x = b.lo.x + step / 2; x < b.hi.x; x += step)
      if (inside(x, y)) out.push_back({{x, y, z}, {0, 0, normalZ}});
}

// Resamples a polyline (open) at equal arc-length spacing close to step.
std::vector<Vec2> resample(const std::vector<Vec2>& line, double step) {
  std::vector<double> cumulative(line.size(), 0.0);
  for (size_t i = 1; i < line.size(); ++i) cumulative[i] = cumulative[i - 1] + norm(line[i] - line[i - 1]);
  const double length = cumulative.back();
  const int count = std::max(1, static_cast<int>(std::lround(length / step)));
  std::vector<Vec2> out;
  size_t i = 0;
  for (int k = 0; k <= count; ++k) {
    const double s = length * k / count;
    while (i + 2 < line.size() && cumulative[i + 1] < s) ++i;
    const double span = cumulative[i + 1] - cumulative[i];
    const double f = span > 0 ? std::clamp((s - cumulative[i]) / span, 0.0, 1.0) : 0;
    out.push_back(line[i] + (line[i + 1] - line[i]) * f);
  }
  return out;
}

// The outlines of a band at distance rho from its curve: both offset curves and the end
// circles, each point kept where the band's own distance says it is at rho (which also
// trims the inner offset where it folds), with its outward normal in the plane.
void bandOutline(const Parabola& curve, double rho, double step, std::vector<std::pair<Vec2, Vec2>>& out) {
  std::vector<std::vector<Vec2>> outlines;
  for (double side : {-1.0, 1.0}) {
    std::vector<Vec2> line;
    const int n = 4000;
    for (int i = 0; i <= n; ++i) {
      const double x = -curve.xEnd + 2 * curve.xEnd * i / n;
      const Vec2 t = curve.tangent(x);
      line.push_back(curve.at(x) + Vec2{-t.y, t.x} * (side * rho));
    }
    outlines.push_back(resample(line, step));
  }
  for (double endX : {-curve.xEnd, curve.xEnd}) {
    std::vector<Vec2> circle;
    for (double t : ellipseParameters(rho, rho, step)) circle.push_back(curve.at(endX) + Vec2{std::cos(t), std::sin(t)} * rho);
    outlines.push_back(circle);
  }
  for (const auto& outline : outlines)
    for (const Vec2& q : outline) {
      const Vec2 foot = curve.at(curve.nearestX(q));
      const Vec2 d = q - foot;
      if (std::fabs(norm(d) - rho) > 1e-6 * rho + 1e-9) continue;
      out.push_back({q, Parabola::normalized2(d)});
    }
}

void sampleBand(const ArchBand& s, double step, std::vector<SurfacePoint>& out) {
  const Box3 b = box(Solid{s});
  auto inBand = [&](double x, double y) {
    const Vec2 q{x, y};
    return norm(q - s.curve.at(s.curve.nearestX(q))) <= s.halfWidth;
  };
  sampleFace(b, s.zHigh, 1, step, inBand, out);
  sampleFace(b, s.zLow, -1, step, inBand, out);
  std::vector<std::pair<Vec2, Vec2>> wall;
  bandOutline(s.curve, s.halfWidth, step, wall);
  const std::vector<double> zs = levels(s.zLow, s.zHigh, step);
  for (const auto& [q, n] : wall)
    for (double z : zs) out.push_back({{q.x, q.y, z}, {n.x, n.y, 0}});
}

// A band with a formed back edge or cuts: its faces, its cross-section's outer profile
// swept along the outline at each profile point's distance, and each cut's plane face.
void sampleShapedBand(const ArchBand& s, double step, std::vector<SurfacePoint>& out) {
  const Box3 b = box(Solid{s});
  const double e = s.edge == BandEdge::Square ? 0.0 : s.edgeSize;
  const double back = s.backHigh ? s.zHigh : s.zLow, front = s.backHigh ? s.zLow : s.zHigh, sb = s.backHigh ? 1.0 : -1.0;
  auto keptByCuts = [&](Vec2 q, const VerticalCut* except) {
    for (const VerticalCut& c : s.cuts)
      if (&c != except && dot(c.normal, q) > c.offset + 1e-9) return false;
    return true;
  };
  auto rhoOf = [&](Vec2 q) { return norm(q - s.curve.at(s.curve.nearestX(q))); };
  sampleFace(b, front, -sb, step, [&](double x, double y) { return rhoOf({x, y}) <= s.halfWidth && keptByCuts({x, y}, nullptr); }, out);
  sampleFace(b, back, sb, step, [&](double x, double y) { return rhoOf({x, y}) <= s.halfWidth - e && keptByCuts({x, y}, nullptr); }, out);
  // The profile from the front face's rim to the back face's: (rho, z, normal across, normal z).
  struct ProfilePoint { double rho, z, nr, nz; };
  std::vector<ProfilePoint> profile;
  for (double z : levels(std::min(front, back - sb * e), std::max(front, back - sb * e), step)) profile.push_back({s.halfWidth, z, 1, 0});
  if (e > 0) {
    const int n = std::max(1, static_cast<int>(std::ceil(e * (s.edge == BandEdge::Rounded ? kPi / 2 : std::sqrt(2.0)) / step)));
    for (int i = 1; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      if (s.edge == BandEdge::Rounded) {
        const double phi = f * kPi / 2;
        profile.push_back({s.halfWidth - e + e * std::cos(phi), back - sb * e + sb * e * std::sin(phi), std::cos(phi), sb * std::sin(phi)});
      } else {
        profile.push_back({s.halfWidth - e * f, back - sb * e * (1 - f), 1 / std::sqrt(2.0), sb / std::sqrt(2.0)});
      }
    }
  }
  for (const ProfilePoint& pp : profile) {
    if (pp.rho <= 0) continue;
    std::vector<std::pair<Vec2, Vec2>> ring;
    bandOutline(s.curve, pp.rho, step, ring);
    for (const auto& [q, n] : ring)
      if (keptByCuts(q, nullptr)) out.push_back({{q.x, q.y, pp.z}, normalized(Vec3{n.x * pp.nr, n.y * pp.nr, pp.nz})});
  }
  // Each cut's face: along its line inside the outline and the other cuts, over the
  // cross-section's height at that distance from the curve.
  const double reach = norm(b.hi - b.lo);
  for (const VerticalCut& c : s.cuts) {
    const Vec2 along{-c.normal.y, c.normal.x}, origin = c.normal * c.offset;
    for (double t = -reach; t <= reach; t += step) {
      const Vec2 q = origin + along * t;
      const double rho = rhoOf(q);
      if (rho > s.halfWidth || !keptByCuts(q, &c)) continue;
      double backAt = back;  // the back face's height at rho, lowered on the formed edge
      if (e > 0 && rho > s.halfWidth - e) {
        const double u = rho - (s.halfWidth - e);
        backAt = back - sb * (s.edge == BandEdge::Rounded ? e - std::sqrt(std::max(0.0, e * e - u * u)) : u);
      }
      for (double z : levels(std::min(front, backAt), std::max(front, backAt), step)) out.push_back({{q.x, q.y, z}, {c.normal.x, c.normal.y, 0}});
    }
  }
}

void sampleColumn(const EllipticColumn& s, double step, std::vector<SurfacePoint>& out) {
  const std::vector<double> zs = levels(s.zLow, s.zHigh, step);
  for (double t : ellipseParameters(s.a, s.b, step)) {
    const Vec2 p = s.centre + rotate({s.a * std::cos(t), s.b * std::sin(t)}, s.angle);
    const Vec2 n = Parabola::normalized2(rotate({std::cos(t) / s.a, std::sin(t) / s.b}, s.angle));
    for (double z : zs) out.push_back({{p.x, p.y, z}, {n.x, n.y, 0}});
  }
  const Box3 b = box(Solid{s});
  auto inside = [&](double x, double y) {
    const Vec2 l = rotate(Vec2{x, y} - s.centre, -s.angle);
    return (l.x / s.a) * (l.x / s.a) + (l.y / s.b) * (l.y / s.b) <= 1;
  };
  sampleFace(b, s.zHigh, 1, step, inside, out);
  sampleFace(b, s.zLow, -1, step, inside, out);
}

// Rings of constant polar angle, spaced along the longest meridian, each ring sampled by arc length.
void sampleEllipsoid(const Ellipsoid& s, double step, std::vector<SurfacePoint>& out) {
  const double m = std::max(s.a, s.b);
  std::vector<double> phis{0.0};
  for (double phi = 0; phi < kPi;) {
    const double speed = std::hypot(m * std::cos(phi), s.c * std::sin(phi));
    phi += step / std::max(speed, 1e-6);
    phis.push_back(std::min(phi, kPi));
  }
  for (double phi : phis) {
    const double r = std::sin(phi);
    const double z = s.c * std::cos(phi);
    std::vector<double> ts{0.0};
    if (r * m > step / 4) ts = ellipseParameters(s.a * r, s.b * r, step);
    for (double t : ts) {
      const Vec3 local{s.a * r * std::cos(t), s.b * r * std::sin(t), z};
      const Vec3 gradient{local.x / (s.a * s.a), local.y / (s.b * s.b), local.z / (s.c * s.c)};
      const Vec2 pxy = rotate({local.x, local.y}, s.angle);
      const Vec2 nxy = rotate({gradient.x, gradient.y}, s.angle);
      out.push_back({s.centre + Vec3{pxy.x, pxy.y, local.z}, normalized(Vec3{nxy.x, nxy.y, gradient.z})});
    }
  }
}

void sampleCylinder(const VerticalCylinder& s, double step, std::vector<SurfacePoint>& out) {
  sampleColumn(EllipticColumn{s.centre, 0, s.radius, s.radius, s.zLow, s.zHigh}, step, out);
}

// A vertical cylinder sampled at the origin, then carried onto the cylinder's own frame.
void sampleTiltedCylinder(const Cylinder& s, double step, std::vector<SurfacePoint>& out) {
  if (s.axis.x == 0 && s.axis.y == 0) {  // upright: the vertical cylinder's samples, exactly
    const Vec3 e = s.end();
    sampleCylinder(VerticalCylinder{{s.base.x, s.base.y}, s.radius, std::min(s.base.z, e.z), std::max(s.base.z, e.z)}, step, out);
    return;
  }
  const Vec3 w = s.axis;
  const Vec3 helper = std::fabs(w.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  const Vec3 u = normalized(cross(helper, w)), v = cross(w, u);
  std::vector<SurfacePoint> local;
  sampleColumn(EllipticColumn{{0, 0}, 0, s.radius, s.radius, 0, s.length}, step, local);
  for (const SurfacePoint& q : local)
    out.push_back({s.base + u * q.position.x + v * q.position.y + w * q.position.z,
                   u * q.normal.x + v * q.normal.y + w * q.normal.z});
}

void sampleSphere(const Sphere& s, double step, std::vector<SurfacePoint>& out) {
  sampleEllipsoid(Ellipsoid{s.centre, 0, s.radius, s.radius, s.radius}, step, out);
}

}  // namespace

void Box3::extend(const Box3& b) {
  lo = {std::min(lo.x, b.lo.x), std::min(lo.y, b.lo.y), std::min(lo.z, b.lo.z)};
  hi = {std::max(hi.x, b.hi.x), std::max(hi.y, b.hi.y), std::max(hi.z, b.hi.z)};
}

double Parabola::nearestX(Vec2 q) const {
  // Stationary points of |(x, y0 + c x²) - q|²: 2c²x³ + (1 - 2c(qy - y0))x - qx = 0.
  const double Y = q.y - y0;
  const double p = (1 - 2 * c * Y) / (2 * c * c);
  const double r = -q.x / (2 * c * c);
  double candidates[5] = {-xEnd, xEnd, 0, 0, 0};
  int n = 2;
  const double D = r * r / 4 + p * p * p / 27;
  if (D >= 0) {
    const double sq = std::sqrt(D);
    candidates[n++] = std::cbrt(-r / 2 + sq) + std::cbrt(-r / 2 - sq);
  } else {
    const double rho = 2 * std::sqrt(-p / 3);
    const double theta = std::acos(std::clamp(3 * r / (p * rho), -1.0, 1.0)) / 3;
    for (int k = 0; k < 3; ++k) candidates[n++] = rho * std::cos(theta - 2 * kPi * k / 3);
  }
  double best = 0, bestD = INFINITY;
  for (int i = 0; i < n; ++i) {
    double x = std::clamp(candidates[i], -xEnd, xEnd);
    // One Newton step polishes roots lost to cancellation near the discriminant's zero.
    if (i >= 2) {
      const double f = 2 * c * c * x * x * x + (1 - 2 * c * Y) * x - q.x;
      const double df = 6 * c * c * x * x + (1 - 2 * c * Y);
      if (std::fabs(df) > 1e-12) x = std::clamp(x - f / df, -xEnd, xEnd);
    }
    const Vec2 d = at(x) - q;
    const double dd = dot(d, d);
    if (dd < bestD) {
      bestD = dd;
      best = x;
    }
  }
  return best;
}

double bound(const ArchBand& s, Vec3 p) {
  const Vec2 q{p.x, p.y};
  const double dxy = norm(q - s.curve.at(s.curve.nearestX(q))) - s.halfWidth;
  double d = prismSlab(dxy, slabDistance(p.z, s.zLow, s.zHigh));
  if (s.plain()) return d;
  // p -> (rho, z) moves no point further than p moves, so the cross-section's distance
  // bounds the solid's. In the back corner's quadrant (u, v > 0) the rounded corner's
  // distance is exact; a chamfer and the cuts are half-planes (a lower bound outside).
  if (s.edge != BandEdge::Square && s.edgeSize > 0) {
    const double e = s.edgeSize, back = s.backHigh ? s.zHigh : s.zLow, sb = s.backHigh ? 1.0 : -1.0;
    const double u = dxy + e, v = sb * (p.z - back) + e;
    if (s.edge == BandEdge::Rounded) {
      if (u > 0 && v > 0) d = std::hypot(u, v) - e;
    } else {
      d = std::max(d, (u + v - e) / std::sqrt(2.0));
    }
  }
  for (const VerticalCut& c : s.cuts) d = std::max(d, dot(c.normal, q) - c.offset);
  return d;
}

double bound(const EllipticColumn& s, Vec3 p) {
  const Vec2 l = rotate(Vec2{p.x, p.y} - s.centre, -s.angle);
  const double r = std::hypot(l.x / s.a, l.y / s.b);
  return prismSlab(std::min(s.a, s.b) * (r - 1), slabDistance(p.z, s.zLow, s.zHigh));
}

double bound(const Ellipsoid& s, Vec3 p) {
  const Vec2 l = rotate(Vec2{p.x - s.centre.x, p.y - s.centre.y}, -s.angle);
  const double r = std::sqrt((l.x / s.a) * (l.x / s.a) + (l.y / s.b) * (l.y / s.b) +
                             ((p.z - s.centre.z) / s.c) * ((p.z - s.centre.z) / s.c));
  return std::min({s.a, s.b, s.c}) * (r - 1);
}

double bound(const Cylinder& s, Vec3 p) {
  const Vec3 d = p - s.base;
  const double t = dot(d, s.axis);
  return prismSlab(norm(d - s.axis * t) - s.radius, slabDistance(t, 0, s.length));
}

double bound(const VerticalCylinder& s, Vec3 p) {
  return prismSlab(std::hypot(p.x - s.centre.x, p.y - s.centre.y) - s.radius, slabDistance(p.z, s.zLow, s.zHigh));
}

double bound(const Sphere& s, Vec3 p) { return norm(p - s.centre) - s.radius; }

double bound(const Posed& s, Vec3 p) { return bound(*s.solid, s.pivot + s.rotation.transposed() * (p - s.pivot)); }

double bound(const Solid& s, Vec3 p) {
  return std::visit([&](const auto& shape) { return bound(shape, p); }, s);
}

Box3 box(const Solid& solid) {
  struct Visitor {
    Box3 operator()(const ArchBand& s) const {
      const double yEnd = s.curve.y0 + s.curve.c * s.curve.xEnd * s.curve.xEnd;
      return {{-s.curve.xEnd - s.halfWidth, s.curve.y0 - s.halfWidth, s.zLow},
              {s.curve.xEnd + s.halfWidth, yEnd + s.halfWidth, s.zHigh}};
    }
    Box3 operator()(const EllipticColumn& s) const {
      const double m = std::max(s.a, s.b);
      return {{s.centre.x - m, s.centre.y - m, s.zLow}, {s.centre.x + m, s.centre.y + m, s.zHigh}};
    }
    Box3 operator()(const Ellipsoid& s) const {
      const double m = std::max(s.a, s.b);
      return {s.centre - Vec3{m, m, s.c}, s.centre + Vec3{m, m, s.c}};
    }
    Box3 operator()(const VerticalCylinder& s) const {
      return {{s.centre.x - s.radius, s.centre.y - s.radius, s.zLow}, {s.centre.x + s.radius, s.centre.y + s.radius, s.zHigh}};
    }
    Box3 operator()(const Cylinder& s) const {
      // The exact box of a capped cylinder: its end discs reach r·sqrt(1 − a_i²) along axis i.
      auto reach = [&](double a) { return s.radius * std::sqrt(std::max(0.0, 1 - a * a)); };
      const Vec3 r{reach(s.axis.x), reach(s.axis.y), reach(s.axis.z)}, e = s.end();
      return {Vec3{std::min(s.base.x, e.x), std::min(s.base.y, e.y), std::min(s.base.z, e.z)} - r,
              Vec3{std::max(s.base.x, e.x), std::max(s.base.y, e.y), std::max(s.base.z, e.z)} + r};
    }
    Box3 operator()(const Sphere& s) const {
      const Vec3 r{s.radius, s.radius, s.radius};
      return {s.centre - r, s.centre + r};
    }
    Box3 operator()(const Posed& s) const {  // the turned corners of the solid's own box
      const Box3 inner = box(*s.solid);
      Box3 out{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
      for (int k = 0; k < 8; ++k) {
        const Vec3 c{k & 1 ? inner.hi.x : inner.lo.x, k & 2 ? inner.hi.y : inner.lo.y, k & 4 ? inner.hi.z : inner.lo.z};
        const Vec3 q = s.pivot + s.rotation * (c - s.pivot);
        out.extend({q, q});
      }
      return out;
    }
  };
  return std::visit(Visitor{}, solid);
}

void sampleSurface(const Solid& solid, double step, std::vector<SurfacePoint>& out) {
  struct Visitor {
    double step;
    std::vector<SurfacePoint>& out;
    void operator()(const ArchBand& s) const { s.plain() ? sampleBand(s, step, out) : sampleShapedBand(s, step, out); }
    void operator()(const EllipticColumn& s) const { sampleColumn(s, step, out); }
    void operator()(const Ellipsoid& s) const { sampleEllipsoid(s, step, out); }
    void operator()(const VerticalCylinder& s) const { sampleCylinder(s, step, out); }
    void operator()(const Cylinder& s) const { sampleTiltedCylinder(s, step, out); }
    void operator()(const Sphere& s) const { sampleSphere(s, step, out); }
    void operator()(const Posed& s) const {
      std::vector<SurfacePoint> local;
      sampleSurface(*s.solid, step, local);
      for (const SurfacePoint& q : local) out.push_back({s.pivot + s.rotation * (q.position - s.pivot), s.rotation * q.normal});
    }
  };
  std::visit(Visitor{step, out}, solid);
}

}  // namespace divitor::phantom
