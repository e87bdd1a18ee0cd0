#include "core/contour/medial_axis.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/contour/contour.h"
#include "core/contour/loop_index.h"

namespace divitor::contour {

double distanceToLoops(const std::vector<std::vector<Vec2>>& loops, Vec2 p, Vec2* nearest) {
  double best = 1e300;
  for (const auto& loop : loops) {
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = loop[i], b = loop[(i + 1) % n];
      const Vec2 q = closestOnSegment(p, a, b);
      const double d = norm(p - q);  // as segmentDistance (LoopIndex must match it bit for bit)
      if (d < best) {
        best = d;
        if (nearest) *nearest = q;
      }
    }
  }
  return best;
}

MedialAxis medialAxis(const std::vector<std::vector<Vec2>>& loops, double spacing) {
  Box2 box;
  for (const auto& loop : loops)
    for (const Vec2 p : loop) box.add(p);
  // Local coordinates keep float precision (Subdiv2D works in float).
  const Vec2 origin = box.lo;
  const double margin = 2 * spacing + 1;
  cv::Subdiv2D subdiv(cv::Rect2f(static_cast<float>(-margin), static_cast<float>(-margin),
                                 static_cast<float>(box.hi.x - box.lo.x + 2 * margin),
                                 static_cast<float>(box.hi.y - box.lo.y + 2 * margin)));
  std::vector<cv::Point2f> samples;
  for (const auto& loop : loops) {
    for (size_t i = 0; i < loop.size(); ++i) {
      const Vec2 a = loop[i] - origin, b = loop[(i + 1) % loop.size()] - origin;
      const int steps = std::max(1, static_cast<int>(std::ceil(norm(b - a) / spacing)));
      for (int s = 0; s < steps; ++s) {
        const Vec2 p = a + (b - a) * (static_cast<double>(s) / steps);
        samples.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
      }
    }
  }
  subdiv.insert(samples);
  std::vector<std::vector<cv::Point2f>> facets;
  std::vector<cv::Point2f> centres;
  subdiv.getVoronoiFacetList({}, facets, centres);

  MedialAxis axis;
  std::map<std::pair<long long, long long>, int> index;  // Voronoi vertices shared by facets
  const double quantum = spacing * 1e-3;
  const LoopIndex edges(loops);
  auto vertexId = [&](cv::Point2f f) -> int {
    const Vec2 p{f.x + origin.x, f.y + origin.y};
    const std::pair<long long, long long> key{std::llround(p.x / quantum), std::llround(p.y / quantum)};
    if (auto it = index.find(key); it != index.end()) return it->second;
    int id = -1;
    if (edges.inside(p)) {
      id = static_cast<int>(axis.points.size());
      axis.points.push_back({p, edges.distance(p)});
    }
    index.emplace(key, id);
    return id;
  };
  std::map<std::pair<int, int>, bool> seen;
  for (const auto& facet : facets) {
    for (size_t i = 0; i < facet.size(); ++i) {
      const int a = vertexId(facet[i]), b = vertexId(facet[(i + 1) % facet.size()]);
      if (a < 0 || b < 0 || a == b) continue;
      const auto key = std::minmax(a, b);
      if (seen.emplace(key, true).second) axis.edges.emplace_back(key.first, key.second);
    }
  }
  return axis;
}

}  // namespace divitor::contour
