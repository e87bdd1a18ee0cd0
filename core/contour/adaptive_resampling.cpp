#include "core/contour/adaptive_resampling.h"

#include <algorithm>
#include <cmath>

namespace divitor::contour {

namespace {

std::vector<double> cumulativeArc(const std::vector<Vec2>& loop) {
  std::vector<double> s(loop.size() + 1, 0.0);
  for (size_t i = 0; i < loop.size(); ++i) s[i + 1] = s[i] + norm(loop[(i + 1) % loop.size()] - loop[i]);
  return s;
}

// Point at arc length t (wrapped) on the closed polyline; `hint` walks forward.
Vec2 pointAt(const std::vector<Vec2>& loop, const std::vector<double>& s, double t, size_t& hint) {
  const double total = s.back();
  t = std::fmod(t, total);
  if (t < 0) t += total;
  const size_t n = loop.size();
  if (hint >= n || s[hint] > t) hint = static_cast<size_t>(std::upper_bound(s.begin(), s.end(), t) - s.begin()) - 1;
  while (hint + 1 < s.size() && s[hint + 1] < t) ++hint;
  hint = std::min(hint, n - 1);
  const double len = s[hint + 1] - s[hint];
  const double f = len > 0 ? (t - s[hint]) / len : 0.0;
  return loop[hint] + (loop[(hint + 1) % n] - loop[hint]) * f;
}

}  // namespace

std::vector<double> curvatureOf(const std::vector<Vec2>& loop, double window) {
  const std::vector<double> s = cumulativeArc(loop);
  const double total = s.back();
  const double w = std::min(window, total / 6);
  std::vector<double> k(loop.size(), 0.0);
  size_t hb = 0, ha = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec2 before = pointAt(loop, s, s[i] - w, hb);
    const Vec2 after = pointAt(loop, s, s[i] + w, ha);
    const Vec2 d1 = loop[i] - before, d2 = after - loop[i];
    const double angle = std::atan2(std::abs(cross(d1, d2)), dot(d1, d2));
    k[i] = angle / w;  // each chord turns by half the arc angle w/R: their angle is w/R
  }
  return k;
}

std::vector<Vec2> resampleAdaptive(const std::vector<Vec2>& loop, const ResamplingOptions& o) {
  const size_t n = loop.size();
  const std::vector<double> k0 = curvatureOf(loop, o.curvatureWindow);
  // Start where curvature is highest, so that a corner is kept exactly.
  const size_t start = static_cast<size_t>(std::max_element(k0.begin(), k0.end()) - k0.begin());
  std::vector<Vec2> rot(n);
  std::vector<double> k(n);
  for (size_t i = 0; i < n; ++i) {
    rot[i] = loop[(start + i) % n];
    k[i] = k0[(start + i) % n];
  }
  const std::vector<double> s = cumulativeArc(rot);
  const double total = s.back();
  if (total <= 0) return loop;
  const double maxSpacing = std::min(o.maxSpacing, total / o.minPoints);
  const double minSpacing = std::min(o.minSpacing, maxSpacing);
  auto spacingAt = [&](double kappa) {
    const double l = kappa > 0 ? std::sqrt(8 * o.tolerance / kappa) : maxSpacing;
    return std::clamp(l, minSpacing, maxSpacing);
  };
  std::vector<Vec2> out;
  double t = 0, lastStep = maxSpacing;
  size_t v = 0, hint = 0;  // v: last vertex at or before t
  while (t < total) {
    out.push_back(pointAt(rot, s, t, hint));
    // The smallest spacing asked for by the vertices the next step covers.
    double step = spacingAt(k[v]);
    for (size_t u = v + 1; u < n && s[u] <= t + step; ++u) step = std::min(step, spacingAt(k[u]));
    t += step;
    lastStep = step;
    while (v + 1 < n && s[v + 1] <= t) ++v;
  }
  // The last gap (back to the start) closes the loop; drop the last point if it is too short.
  const double lastGap = total - (t - lastStep);
  if (out.size() > 3 && lastGap < 0.5 * minSpacing) out.pop_back();
  return out;
}

}  // namespace divitor::contour
