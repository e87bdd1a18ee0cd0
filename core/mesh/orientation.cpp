#include "core/mesh/orientation.h"

#include <queue>

#include "core/mesh/edge_map.h"

namespace divitor {

namespace {
double signedVolumeOf(const Mesh& mesh, const Triangle& t) {
  const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
  return dot(a, cross(b, c)) / 6.0;
}
}  // namespace

double signedVolume(const Mesh& mesh) {
  double v = 0;
  for (const Triangle& t : mesh.triangles) v += signedVolumeOf(mesh, t);
  return v;
}

double surfaceArea(const Mesh& mesh) {
  double a = 0;
  for (const Triangle& t : mesh.triangles)
    a += norm(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]])) / 2;
  return a;
}

OrientationResult orientOutward(Mesh& mesh) {
  OrientationResult result;
  const std::vector<Triangle> original = mesh.triangles;
  const std::vector<MeshEdge> edges = buildEdges(mesh);
  // Per face, its manifold edges (exactly two users).
  std::vector<std::vector<uint32_t>> faceEdges(mesh.triangles.size());
  std::vector<bool> closedFace(mesh.triangles.size(), true);
  for (uint32_t e = 0; e < edges.size(); ++e) {
    if (edges[e].uses.size() == 2) {
      for (const EdgeUse& u : edges[e].uses) faceEdges[u.face].push_back(e);
    } else {
      for (const EdgeUse& u : edges[e].uses) closedFace[u.face] = false;
    }
  }
  std::vector<int> patch(mesh.triangles.size(), -1);
  std::vector<uint32_t> members;
  int nextPatch = 0;
  for (uint32_t seed = 0; seed < mesh.triangles.size(); ++seed) {
    if (patch[seed] >= 0) continue;
    members.clear();
    bool closed = true;
    std::queue<uint32_t> todo;
    patch[seed] = nextPatch;
    todo.push(seed);
    while (!todo.empty()) {
      const uint32_t f = todo.front();
      todo.pop();
      members.push_back(f);
      closed = closed && closedFace[f];
      for (uint32_t e : faceEdges[f]) {
        const MeshEdge& edge = edges[e];
        const EdgeUse& mine = edge.uses[0].face == f ? edge.uses[0] : edge.uses[1];
        const EdgeUse& other = edge.uses[0].face == f ? edge.uses[1] : edge.uses[0];
        if (other.face == f) continue;
        // Consistent neighbours traverse the shared edge in opposite directions.
        const bool conflict = runsForward(mesh, edge, mine) == runsForward(mesh, edge, other);
        if (patch[other.face] >= 0) {
          if (conflict) result.orientable = false;
          continue;
        }
        if (conflict) {
          Triangle& t = mesh.triangles[other.face];
          std::swap(t[1], t[2]);
        }
        patch[other.face] = nextPatch;
        todo.push(other.face);
      }
    }
    ++nextPatch;
    if (closed) {
      double volume = 0;
      for (uint32_t f : members) volume += signedVolumeOf(mesh, mesh.triangles[f]);
      if (volume < 0) {
        for (uint32_t f : members) std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
        ++result.flippedComponents;
      }
    }
  }
  for (size_t f = 0; f < original.size(); ++f) result.flippedFaces += original[f] != mesh.triangles[f];
  return result;
}

}  // namespace divitor
