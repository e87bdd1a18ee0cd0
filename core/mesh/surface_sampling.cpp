#include "core/mesh/surface_sampling.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/mesh/normals.h"

namespace divitor {

PointCloud sampleSurface(const Mesh& mesh, size_t count, uint64_t seed) {
  PointCloud out;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    total += norm(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]])) / 2;
    cumulative[f] = total;
  }
  if (!(total > 0) || count == 0) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  out.points.reserve(count);
  out.normals.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const double pick = unit(rng) * total;
    const size_t f = std::min<size_t>(
        static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()),
        cumulative.size() - 1);
    const Triangle& t = mesh.triangles[f];
    const double s = std::sqrt(unit(rng)), r = unit(rng);
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    out.points.push_back(a * (1 - s) + b * (s * (1 - r)) + c * (s * r));
    out.normals.push_back(faceNormal(mesh, t));
  }
  return out;
}

}  // namespace divitor
