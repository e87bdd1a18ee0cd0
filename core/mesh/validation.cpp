#include "core/mesh/validation.h"

#include <algorithm>
#include <sstream>

#include "core/mesh/components.h"
#include "core/mesh/edge_map.h"
#include "core/mesh/orientation.h"
#include "core/mesh/self_intersections.h"
#include "core/mesh/weld.h"

namespace divitor {

namespace {

// Fans around each vertex: faces at v are joined when they share an edge (v, x). A
// manifold vertex has one fan (a disc, or a half-disc on the boundary).
size_t countNonManifoldVertices(const Mesh& mesh) {
  std::vector<std::vector<uint32_t>> facesAt(mesh.vertices.size());
  for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (uint32_t v : mesh.triangles[f]) facesAt[v].push_back(f);
  size_t bad = 0;
  std::vector<std::pair<uint32_t, uint32_t>> spokes;  // (other vertex, local face)
  for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto& around = facesAt[v];
    if (around.size() <= 1) continue;
    spokes.clear();
    for (uint32_t k = 0; k < around.size(); ++k)
      for (uint32_t x : mesh.triangles[around[k]])
        if (x != v) spokes.push_back({x, k});
    std::sort(spokes.begin(), spokes.end());
    DisjointSets fans(around.size());
    for (size_t i = 1; i < spokes.size(); ++i)
      if (spokes[i].first == spokes[i - 1].first) fans.unite(spokes[i].second, spokes[i - 1].second);
    uint32_t root = fans.find(0);
    for (uint32_t k = 1; k < around.size(); ++k)
      if (fans.find(k) != root) {
        ++bad;
        break;
      }
  }
  return bad;
}

}  // namespace

std::optional<int64_t> MeshReport::genus() const {
  if (!closed() || !manifold() || !consistentlyOriented()) return std::nullopt;
  return (2 * static_cast<int64_t>(components) - eulerCharacteristic) / 2;
}

bool MeshReport::valid() const {
  return closed() && manifold() && consistentlyOriented() && degenerateFaces == 0 && volume > 0 &&
         (!selfIntersectingPairs || *selfIntersectingPairs == 0);
}

std::string MeshReport::describe() const {
  std::ostringstream s;
  auto yn = [](bool b) { return b ? "yes" : "no"; };
  s << "vertices: " << vertices << "\n"
    << "triangles: " << faces << "\n"
    << "edges: " << edges << "\n"
    << "components: " << components << "\n"
    << "closed: " << yn(closed()) << " (boundary edges " << boundaryEdges << ")\n"
    << "manifold: " << yn(manifold()) << " (non-manifold edges " << nonManifoldEdges << ", vertices "
    << nonManifoldVertices << ")\n"
    << "oriented: " << yn(consistentlyOriented()) << " (inconsistent edges " << inconsistentEdges << ")\n"
    << "degenerate faces: " << degenerateFaces << "\n";
  if (selfIntersectingPairs)
    s << "self-intersecting pairs: " << *selfIntersectingPairs << (selfIntersectionsTruncated ? "+" : "") << "\n";
  else
    s << "self-intersecting pairs: not checked\n";
  s << "euler characteristic: " << eulerCharacteristic << "\n";
  if (auto g = genus()) s << "genus: " << *g << "\n";
  s << "area mm2: " << area << "\n"
    << "volume mm3: " << volume << "\n"
    << "valid: " << yn(valid()) << "\n";
  return s.str();
}

MeshReport validateMesh(const Mesh& input, const ValidationOptions& options) {
  MeshReport r;
  // Faces with an index past the vertices are counted and left out of everything else.
  Mesh mesh;
  mesh.vertices = input.vertices;
  mesh.triangles.reserve(input.triangles.size());
  for (const Triangle& t : input.triangles) {
    if (t[0] >= input.vertices.size() || t[1] >= input.vertices.size() || t[2] >= input.vertices.size())
      ++r.invalidIndices;
    else
      mesh.triangles.push_back(t);
  }
  r.faces = input.triangles.size();

  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles) {
    for (uint32_t i : t) used[i] = true;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        isDegenerateTriangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]))
      ++r.degenerateFaces;
  }
  r.vertices = static_cast<size_t>(std::count(used.begin(), used.end(), true));
  r.unreferencedVertices = mesh.vertices.size() - r.vertices;

  const std::vector<MeshEdge> edges = buildEdges(mesh);
  r.edges = edges.size();
  for (const MeshEdge& e : edges) {
    if (e.uses.size() == 1) ++r.boundaryEdges;
    if (e.uses.size() >= 3) ++r.nonManifoldEdges;
    if (e.uses.size() == 2 && runsForward(mesh, e, e.uses[0]) == runsForward(mesh, e, e.uses[1])) ++r.inconsistentEdges;
  }
  r.nonManifoldVertices = countNonManifoldVertices(mesh);
  r.components = faceComponents(mesh).count;
  r.eulerCharacteristic = static_cast<int64_t>(r.vertices) - static_cast<int64_t>(r.edges) +
                          static_cast<int64_t>(mesh.triangles.size());
  r.area = surfaceArea(mesh);
  r.volume = signedVolume(mesh);
  if (options.checkSelfIntersections) {
    const SelfIntersections si = findSelfIntersections(mesh, options.maxIntersectingPairs);
    r.selfIntersectingPairs = si.pairs.size();
    r.selfIntersectionsTruncated = si.truncated;
  }
  return r;
}

}  // namespace divitor
