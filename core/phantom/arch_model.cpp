#include "core/phantom/arch_model.h"

#include <cmath>

namespace divitor::phantom {

namespace {

ToothPlacement placementAt(const Parabola& curve, double x, double side) {
  const Vec2 t = curve.tangent(x);  // towards +x
  const Vec2 distal = t * side;
  const Vec2 buccal{t.y, -t.x};     // away from the concave side of y = y0 + c x²
  return {curve.at(x), distal, buccal};
}

// Distance from a footprint's centre to its boundary in direction dir (unit), the
// footprint turned by the tooth's rotation.
double reach(const ToothPlacement& p, const ToothSpec& s, Vec2 dir) {
  const double turn = s.rotationDeg * 3.141592653589793 / 180;
  const Vec2 d{std::cos(turn) * dir.x + std::sin(turn) * dir.y, -std::sin(turn) * dir.x + std::cos(turn) * dir.y};
  const double u = dot(d, p.distal) / (s.mesiodistal / 2);
  const double v = dot(d, p.buccal) / (s.vestibulolingual / 2);
  return 1.0 / std::sqrt(u * u + v * v);
}

// Largest x in [lo, hi] with f(x) >= 0, for f decreasing in x.
template <class F>
double bisect(double lo, double hi, F f) {
  for (int i = 0; i < 80; ++i) {
    const double mid = (lo + hi) / 2;
    (f(mid) >= 0 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

}  // namespace

ArchParameters archParameters(Jaw jaw) {
  ArchParameters p;
  if (jaw == Jaw::Maxillary) {
    p.curve = Parabola{0.0, 0.05, 40};
    p.faceZ = 9.5;
    p.up = -1;
  } else {
    p.curve = Parabola{1.5, 0.055, 40};
    p.faceZ = -9.5;
    p.up = 1;
  }
  return p;
}

std::vector<ToothPlacement> placeQuadrant(const Parabola& curve, const std::vector<ToothSpec>& specs, double side) {
  std::vector<ToothPlacement> out;
  // Work on x >= 0 and mirror: |x| is the distance from the midline.
  auto at = [&](double ax) { return placementAt(curve, side * ax, side); };
  const ToothSpec& first = specs.front();
  const double x0 = bisect(0, first.mesiodistal, [&](double ax) {
    return reach(at(ax), first, Vec2{-side, 0}) - ax - first.mesialOverlap / 2;
  });
  out.push_back(at(x0));
  double ax = x0;
  for (size_t i = 1; i < specs.size(); ++i) {
    const ToothPlacement prev = out.back();
    const ToothSpec& ps = specs[i - 1];
    const ToothSpec& s = specs[i];
    ax = bisect(ax, ax + ps.mesiodistal + s.mesiodistal + std::max(0.0, -s.mesialOverlap), [&](double cand) {
      const ToothPlacement p = at(cand);
      const Vec2 d = p.centre - prev.centre;
      const double dist = norm(d);
      if (dist < 1e-9) return 1.0;
      const Vec2 dir = d * (1.0 / dist);
      return reach(prev, ps, dir) + reach(p, s, dir * -1.0) - dist - s.mesialOverlap;
    });
    out.push_back(at(ax));
  }
  return out;
}

ArchLayout layArch(Jaw jaw, uint64_t seed, const CastVariation& variation) {
  ArchLayout layout;
  layout.jaw = jaw;
  layout.parameters = archParameters(jaw);
  const ArchParameters& p = layout.parameters;
  // Quadrants 1 and 4 are the patient's right: x < 0 in LPS.
  const int right = jaw == Jaw::Maxillary ? 1 : 4;
  const int left = jaw == Jaw::Maxillary ? 2 : 3;
  for (auto [quadrant, side] : {std::pair{right, -1.0}, std::pair{left, 1.0}}) {
    const auto specs = quadrantSpecs(quadrant, seed, variation);
    const auto places = placeQuadrant(p.curve, specs, side);
    for (size_t i = 0; i < specs.size(); ++i)
      if (!variation.missing.contains(specs[i].fdi)) layout.teeth.push_back(buildTooth(specs[i], places[i], p.faceZ, p.up));
  }
  return layout;
}

}  // namespace divitor::phantom
