#include "core/mesh/components.h"

#include <numeric>

namespace divitor {

DisjointSets::DisjointSets(size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0u); }

uint32_t DisjointSets::find(uint32_t x) {
  while (parent_[x] != x) {
    parent_[x] = parent_[parent_[x]];
    x = parent_[x];
  }
  return x;
}

void DisjointSets::unite(uint32_t a, uint32_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (size_[a] < size_[b]) std::swap(a, b);
  parent_[b] = a;
  size_[a] += size_[b];
}

FaceComponents faceComponents(const Mesh& mesh) {
  DisjointSets sets(mesh.vertices.size());
  for (const Triangle& t : mesh.triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[1], t[2]);
  }
  FaceComponents out;
  out.ofFace.resize(mesh.triangles.size());
  std::vector<uint32_t> number(mesh.vertices.size(), UINT32_MAX);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const uint32_t root = sets.find(mesh.triangles[f][0]);
    if (number[root] == UINT32_MAX) number[root] = static_cast<uint32_t>(out.count++);
    out.ofFace[f] = number[root];
  }
  return out;
}

std::vector<Mesh> splitComponents(const Mesh& mesh) {
  const FaceComponents comps = faceComponents(mesh);
  std::vector<Mesh> parts(comps.count);
  std::vector<uint32_t> local(mesh.vertices.size(), UINT32_MAX);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    Mesh& part = parts[comps.ofFace[f]];
    Triangle t{};
    for (size_t c = 0; c < 3; ++c) {
      const uint32_t v = mesh.triangles[f][c];
      if (local[v] == UINT32_MAX) {
        local[v] = static_cast<uint32_t>(part.vertices.size());
        part.vertices.push_back(mesh.vertices[v]);
        if (mesh.hasLabels()) part.labels.push_back(mesh.labels[v]);
      }
      t[c] = local[v];
    }
    part.triangles.push_back(t);
  }
  return parts;
}

}  // namespace divitor
