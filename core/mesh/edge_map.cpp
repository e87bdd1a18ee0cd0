#include "core/mesh/edge_map.h"

#include <algorithm>

namespace divitor {

std::vector<MeshEdge> buildEdges(const Mesh& mesh) {
  struct HalfEdge {
    uint32_t a, b, face;
    uint8_t corner;
  };
  std::vector<HalfEdge> half;
  half.reserve(mesh.triangles.size() * 3);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    for (uint8_t c = 0; c < 3; ++c) {
      const uint32_t u = t[c], v = t[(c + 1) % 3];
      if (u == v) continue;
      half.push_back({std::min(u, v), std::max(u, v), static_cast<uint32_t>(f), c});
    }
  }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.face < y.face;
  });
  std::vector<MeshEdge> edges;
  for (size_t i = 0; i < half.size();) {
    MeshEdge e{half[i].a, half[i].b, {}};
    for (; i < half.size() && half[i].a == e.a && half[i].b == e.b; ++i) e.uses.push_back({half[i].face, half[i].corner});
    edges.push_back(std::move(e));
  }
  return edges;
}

bool runsForward(const Mesh& mesh, const MeshEdge& edge, const EdgeUse& use) {
  // From the face's current corners, so that it stays right after a face is flipped.
  const Triangle& t = mesh.triangles[use.face];
  for (size_t k = 0; k < 3; ++k)
    if (t[k] == edge.a) return t[(k + 1) % 3] == edge.b;
  return false;
}

}  // namespace divitor
