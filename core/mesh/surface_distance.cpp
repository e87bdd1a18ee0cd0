#include "core/mesh/surface_distance.h"

#include <algorithm>
#include <cmath>

#include "core/error/error.h"
#include "core/mesh/aabb_tree.h"
#include "core/mesh/surface_sampling.h"

namespace divitor {

DistanceStatistics summarizeDistances(std::vector<double> d) {
  DistanceStatistics s;
  s.samples = d.size();
  if (d.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double v : d) {
    sum += v;
    sum2 += v * v;
  }
  s.mean = sum / static_cast<double>(d.size());
  s.rms = std::sqrt(sum2 / static_cast<double>(d.size()));
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it.
  const auto rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(d.size())));
  const size_t k = std::clamp<size_t>(rank, 1, d.size()) - 1;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p95 = d[k];
  // Everything after k is at least d[k]: the 99th percentile is found among those.
  const size_t k99 = std::clamp<size_t>(static_cast<size_t>(std::ceil(0.99 * static_cast<double>(d.size()))), 1, d.size()) - 1;
  std::nth_element(d.begin() + static_cast<std::ptrdiff_t>(k), d.begin() + static_cast<std::ptrdiff_t>(k99), d.end());
  s.p99 = d[k99];
  s.max = *std::max_element(d.begin() + static_cast<std::ptrdiff_t>(k99), d.end());
  return s;
}

std::vector<double> distancesToSurface(const std::vector<Vec3>& queries, const SurfaceData& surface) {
  std::vector<double> out(queries.size());
  if (const Mesh* m = std::get_if<Mesh>(&surface)) {
    const AabbTree tree(*m);
    for (size_t i = 0; i < queries.size(); ++i) out[i] = tree.closest(queries[i]).distance;
    return out;
  }
  const PointCloud& c = std::get<PointCloud>(surface);
  const AabbTree tree(c.points);
  const bool planes = c.normals.size() == c.points.size();
  for (size_t i = 0; i < queries.size(); ++i) {
    const AabbTree::Hit hit = tree.closest(queries[i]);
    out[i] = hit.distance;
    if (planes && norm(c.normals[hit.primitive]) > 0)
      out[i] = std::abs(dot(queries[i] - hit.point, normalized(c.normals[hit.primitive])));
  }
  return out;
}

namespace {

std::vector<Vec3> samplesOf(const SurfaceData& s, const SurfaceDistanceOptions& o, uint64_t seed) {
  if (const Mesh* m = std::get_if<Mesh>(&s)) return sampleSurface(*m, o.samplesPerMesh, seed).points;
  return std::get<PointCloud>(s).points;
}

bool isEmpty(const SurfaceData& s) {
  if (const Mesh* m = std::get_if<Mesh>(&s)) return m->triangles.empty();
  return std::get<PointCloud>(s).points.empty();
}

}  // namespace

SurfaceDistance surfaceDistance(const SurfaceData& a, const SurfaceData& b, const SurfaceDistanceOptions& o) {
  if (isEmpty(a)) throwBadInput("A", "surface has no faces or points");
  if (isEmpty(b)) throwBadInput("B", "surface has no faces or points");
  std::vector<double> ab = distancesToSurface(samplesOf(a, o, o.seed), b);
  std::vector<double> ba = distancesToSurface(samplesOf(b, o, o.seed + 1), a);
  SurfaceDistance r;
  r.aToB = summarizeDistances(ab);
  r.bToA = summarizeDistances(ba);
  ab.insert(ab.end(), ba.begin(), ba.end());
  r.symmetric = summarizeDistances(std::move(ab));
  return r;
}

}  // namespace divitor
