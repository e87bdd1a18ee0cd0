#include "core/mesh/weld.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

#include "core/error/error.h"
#include "core/mesh/predicates.h"

namespace divitor {

namespace {

struct CellKey {
  int64_t x, y, z;
  friend bool operator==(const CellKey&, const CellKey&) = default;
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    return static_cast<size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};
struct BitsHash {
  size_t operator()(const Vec3& v) const {
    uint64_t b[3];
    std::memcpy(b, &v, sizeof b);
    return static_cast<size_t>(b[0] * 0x9E3779B97F4A7C15ULL ^ (b[1] + 0x632BE59BD9B4E019ULL) * 31 ^ b[2] * 0x94D049BB133111EBULL);
  }
};
// Bit-identical, except that +0 and −0 are the same point.
struct SamePoint {
  bool operator()(const Vec3& a, const Vec3& b) const { return a == b; }
};
Vec3 canonicalZero(Vec3 v) {
  for (int k = 0; k < 3; ++k)
    if (v[k] == 0) v[k] = 0.0;
  return v;
}

void remapFaces(Mesh& mesh, const std::vector<uint32_t>& map) {
  for (Triangle& t : mesh.triangles)
    for (uint32_t& i : t) i = map[i];
}

// Keeps the vertices with keep[i] set, in order; map[i] is the new index of i's representative.
void compact(Mesh& mesh, const std::vector<uint32_t>& representative) {
  std::vector<uint32_t> newIndex(mesh.vertices.size(), UINT32_MAX);
  std::vector<Vec3> vertices;
  std::vector<int32_t> labels;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (representative[i] != i) continue;
    newIndex[i] = static_cast<uint32_t>(vertices.size());
    vertices.push_back(mesh.vertices[i]);
    if (mesh.hasLabels()) labels.push_back(mesh.labels[i]);
  }
  std::vector<uint32_t> map(mesh.vertices.size());
  for (size_t i = 0; i < map.size(); ++i) map[i] = newIndex[representative[i]];
  remapFaces(mesh, map);
  mesh.vertices = std::move(vertices);
  mesh.labels = std::move(labels);
}

}  // namespace

bool isDegenerateTriangle(Vec3 a, Vec3 b, Vec3 c) {
  // Collinear in 3D exactly when collinear in all three coordinate projections.
  return orient2d({a.x, a.y}, {b.x, b.y}, {c.x, c.y}) == 0 && orient2d({a.y, a.z}, {b.y, b.z}, {c.y, c.z}) == 0 &&
         orient2d({a.z, a.x}, {b.z, b.x}, {c.z, c.x}) == 0;
}

WeldStatistics weldVertices(Mesh& mesh, double tolerance) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) throwUsage("weldVertices: tolerance must be finite and >= 0");
  WeldStatistics stats;
  const size_t n = mesh.vertices.size();
  std::vector<uint32_t> representative(n);
  if (tolerance == 0) {
    std::unordered_map<Vec3, uint32_t, BitsHash, SamePoint> first;
    first.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      auto [it, inserted] = first.emplace(canonicalZero(mesh.vertices[i]), static_cast<uint32_t>(i));
      representative[i] = it->second;
      if (!inserted) ++stats.mergedVertices;
    }
  } else {
    std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> cells;
    cells.reserve(n);
    const double tol2 = tolerance * tolerance;
    auto cellOf = [&](Vec3 p) {
      return CellKey{static_cast<int64_t>(std::floor(p.x / tolerance)), static_cast<int64_t>(std::floor(p.y / tolerance)),
                     static_cast<int64_t>(std::floor(p.z / tolerance))};
    };
    for (size_t i = 0; i < n; ++i) {
      const Vec3 p = mesh.vertices[i];
      const CellKey c = cellOf(p);
      uint32_t found = static_cast<uint32_t>(i);
      for (int64_t dx = -1; dx <= 1 && found == i; ++dx)
        for (int64_t dy = -1; dy <= 1 && found == i; ++dy)
          for (int64_t dz = -1; dz <= 1 && found == i; ++dz) {
            auto it = cells.find({c.x + dx, c.y + dy, c.z + dz});
            if (it == cells.end()) continue;
            for (uint32_t j : it->second) {
              const Vec3 d = mesh.vertices[j] - p;
              if (dot(d, d) <= tol2) {
                found = j;
                break;
              }
            }
          }
      representative[i] = found;
      if (found == i) cells[c].push_back(found);
      else ++stats.mergedVertices;
    }
  }
  compact(mesh, representative);
  return stats;
}

WeldStatistics removeDegenerateAndDuplicateFaces(Mesh& mesh) {
  WeldStatistics stats;
  auto key = [](Triangle t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  struct KeyHash {
    size_t operator()(const Triangle& t) const {
      return static_cast<size_t>(((static_cast<uint64_t>(t[0]) << 32) | t[1]) * 0x9E3779B97F4A7C15ULL ^ t[2]);
    }
  };
  std::unordered_set<Triangle, KeyHash> seen;
  seen.reserve(mesh.triangles.size());
  std::vector<Triangle> kept;
  kept.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        isDegenerateTriangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) {
      ++stats.degenerateFaces;
      continue;
    }
    if (!seen.insert(key(t)).second) {
      ++stats.duplicateFaces;
      continue;
    }
    kept.push_back(t);
  }
  mesh.triangles = std::move(kept);
  return stats;
}

size_t removeUnusedVertices(Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles)
    for (uint32_t i : t) used[i] = true;
  std::vector<uint32_t> newIndex(mesh.vertices.size(), UINT32_MAX);
  size_t removed = 0;
  std::vector<Vec3> vertices;
  std::vector<int32_t> labels;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!used[i]) {
      ++removed;
      continue;
    }
    newIndex[i] = static_cast<uint32_t>(vertices.size());
    vertices.push_back(mesh.vertices[i]);
    if (mesh.hasLabels()) labels.push_back(mesh.labels[i]);
  }
  remapFaces(mesh, newIndex);
  mesh.vertices = std::move(vertices);
  mesh.labels = std::move(labels);
  return removed;
}

WeldStatistics cleanMesh(Mesh& mesh, double tolerance) {
  WeldStatistics stats = weldVertices(mesh, tolerance);
  const WeldStatistics faces = removeDegenerateAndDuplicateFaces(mesh);
  stats.degenerateFaces = faces.degenerateFaces;
  stats.duplicateFaces = faces.duplicateFaces;
  stats.unusedVertices = removeUnusedVertices(mesh);
  return stats;
}

}  // namespace divitor
