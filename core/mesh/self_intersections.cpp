#include "core/mesh/self_intersections.h"

#include <algorithm>
#include <cmath>

#include "core/mesh/triangle_intersection.h"
#include "core/mesh/weld.h"

namespace divitor {

namespace {

struct Box {
  Vec3 lo, hi;
};

Box boxOf(const Mesh& m, const Triangle& t) {
  Box b{m.vertices[t[0]], m.vertices[t[0]]};
  for (size_t k = 1; k < 3; ++k) {
    const Vec3 p = m.vertices[t[k]];
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], p[a]);
      b.hi[a] = std::max(b.hi[a], p[a]);
    }
  }
  return b;
}

bool overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
  return true;
}

// A uniform grid over the mesh's bounding box, about one cell per triangle, cell edge no
// smaller than the mean triangle extent so that most triangles fall in few cells.
struct Grid {
  Vec3 origin;
  double cell = 1;
  int64_t n[3] = {1, 1, 1};

  int64_t coord(double v, int axis) const {
    const auto c = static_cast<int64_t>(std::floor((v - origin[axis]) / cell));
    return std::clamp<int64_t>(c, 0, n[axis] - 1);
  }
  uint64_t id(int64_t x, int64_t y, int64_t z) const {
    return static_cast<uint64_t>((z * n[1] + y) * n[0] + x);
  }
};

Grid makeGrid(const std::vector<Box>& boxes) {
  Grid g;
  Box all = boxes[0];
  double extent = 0;
  for (const Box& b : boxes) {
    for (int k = 0; k < 3; ++k) {
      all.lo[k] = std::min(all.lo[k], b.lo[k]);
      all.hi[k] = std::max(all.hi[k], b.hi[k]);
      extent += b.hi[k] - b.lo[k];
    }
  }
  extent /= 3.0 * static_cast<double>(boxes.size());
  const Vec3 size = all.hi - all.lo;
  const double volume = std::max(size.x, 1e-12) * std::max(size.y, 1e-12) * std::max(size.z, 1e-12);
  const double byCount = std::cbrt(volume / static_cast<double>(boxes.size()));
  g.cell = std::max({extent * 1.5, byCount, 1e-9 * (norm(size) + 1)});
  g.origin = all.lo;
  for (int k = 0; k < 3; ++k) {
    g.n[k] = std::clamp<int64_t>(static_cast<int64_t>(size[k] / g.cell) + 1, 1, 1 << 20);
  }
  return g;
}

int sharedCorners(const Triangle& a, const Triangle& b, uint32_t shared[3]) {
  int count = 0;
  for (uint32_t i : a)
    if (i == b[0] || i == b[1] || i == b[2]) shared[count++] = i;
  return count;
}

uint32_t otherCorner(const Triangle& t, uint32_t u, uint32_t v) {
  for (uint32_t i : t)
    if (i != u && i != v) return i;
  return t[0];
}


}  // namespace

bool facesIntersect(const Mesh& m, const Triangle& a, const Triangle& b) {
  uint32_t s[3];
  const int n = sharedCorners(a, b, s);
  const auto& P = m.vertices;
  if (n == 0) return trianglesIntersect(P[a[0]], P[a[1]], P[a[2]], P[b[0]], P[b[1]], P[b[2]]);
  if (n == 3) return true;
  if (n == 2) return trianglesSharingEdgeOverlap(P[s[0]], P[s[1]], P[otherCorner(a, s[0], s[1])], P[otherCorner(b, s[0], s[1])]);
  uint32_t a1 = 0, a2 = 0, b1 = 0, b2 = 0;
  for (size_t k = 0; k < 3; ++k) {
    if (a[k] == s[0]) {
      a1 = a[(k + 1) % 3];
      a2 = a[(k + 2) % 3];
    }
    if (b[k] == s[0]) {
      b1 = b[(k + 1) % 3];
      b2 = b[(k + 2) % 3];
    }
  }
  return trianglesSharingVertexOverlap(P[s[0]], P[a1], P[a2], P[b1], P[b2]);
}

SelfIntersections findSelfIntersections(const Mesh& mesh, size_t maxPairs, const std::vector<uint32_t>* groups) {
  SelfIntersections out;
  std::vector<uint32_t> faces;
  for (uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    if (isDegenerateTriangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) continue;
    faces.push_back(f);
  }
  if (faces.size() < 2) return out;
  std::vector<Box> boxes(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) boxes[i] = boxOf(mesh, mesh.triangles[faces[i]]);
  const Grid grid = makeGrid(boxes);

  // (cell, face) entries sorted by cell: each cell's faces are contiguous.
  std::vector<std::pair<uint64_t, uint32_t>> entries;
  entries.reserve(faces.size() * 2);
  for (uint32_t i = 0; i < faces.size(); ++i) {
    const Box& b = boxes[i];
    for (int64_t z = grid.coord(b.lo.z, 2); z <= grid.coord(b.hi.z, 2); ++z)
      for (int64_t y = grid.coord(b.lo.y, 1); y <= grid.coord(b.hi.y, 1); ++y)
        for (int64_t x = grid.coord(b.lo.x, 0); x <= grid.coord(b.hi.x, 0); ++x) entries.push_back({grid.id(x, y, z), i});
  }
  std::sort(entries.begin(), entries.end());

  for (size_t start = 0; start < entries.size();) {
    size_t end = start;
    while (end < entries.size() && entries[end].first == entries[start].first) ++end;
    for (size_t p = start; p < end; ++p) {
      const uint32_t i = entries[p].second;
      for (size_t q = p + 1; q < end; ++q) {
        const uint32_t j = entries[q].second;
        if (groups && (*groups)[faces[i]] == (*groups)[faces[j]]) continue;
        if (!overlap(boxes[i], boxes[j])) continue;
        // Test each pair once: in the cell holding the low corner of the boxes' overlap.
        const Vec3 lo{std::max(boxes[i].lo.x, boxes[j].lo.x), std::max(boxes[i].lo.y, boxes[j].lo.y),
                      std::max(boxes[i].lo.z, boxes[j].lo.z)};
        if (grid.id(grid.coord(lo.x, 0), grid.coord(lo.y, 1), grid.coord(lo.z, 2)) != entries[start].first) continue;
        const uint32_t fi = faces[i], fj = faces[j];
        if (!facesIntersect(mesh, mesh.triangles[fi], mesh.triangles[fj])) continue;
        out.pairs.push_back({std::min(fi, fj), std::max(fi, fj)});
        if (out.pairs.size() >= maxPairs) {
          out.truncated = true;
          std::sort(out.pairs.begin(), out.pairs.end());
          return out;
        }
      }
    }
    start = end;
  }
  std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace divitor
