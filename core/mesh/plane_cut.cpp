#include "core/mesh/plane_cut.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "core/error/error.h"
#include "core/mesh/polygon_triangulation.h"

namespace divitor {

namespace {

// Builds the kept part: vertices strictly below the plane stay; an edge from below to
// above gets a new vertex where it crosses, except that a vertex exactly on the plane is
// its own crossing (so no sliver appears next to it). On-plane vertices count as above
// for choosing faces (a symbolic perturbation), so each face is clipped one way only.
class Clipper {
 public:
  Clipper(const Mesh& mesh, const Plane& plane) : mesh_(mesh), map_(mesh.vertices.size(), UINT32_MAX) {
    const Vec3 n = normalized(plane.normal);
    distance_.reserve(mesh.vertices.size());
    double extent = 0;
    for (const Vec3& v : mesh.vertices) {
      distance_.push_back(dot(v - plane.point, n));
      extent = std::max({extent, std::abs(v.x - plane.point.x), std::abs(v.y - plane.point.y), std::abs(v.z - plane.point.z)});
    }
    // Vertices within rounding distance of the plane are on it: a crossing a hair away
    // from a vertex would make a zero-area sliver and two coincident section points.
    const double snap = 1e-10 * extent;
    for (double& d : distance_)
      if (std::abs(d) <= snap) d = 0;
  }

  bool below(uint32_t v) const { return distance_[v] < 0; }

  uint32_t keep(uint32_t v, int32_t label) {
    if (map_[v] == UINT32_MAX) {
      map_[v] = static_cast<uint32_t>(out.vertices.size());
      out.vertices.push_back(mesh_.vertices[v]);
      if (mesh_.hasLabels()) out.labels.push_back(label);
    }
    return map_[v];
  }
  uint32_t keep(uint32_t v) { return keep(v, mesh_.hasLabels() ? mesh_.labels[v] : 0); }

  // The crossing of edge (u below, w above).
  uint32_t crossing(uint32_t u, uint32_t w) {
    const int32_t label = mesh_.hasLabels() ? mesh_.labels[u] : 0;
    if (distance_[w] == 0) return keep(w, mesh_.hasLabels() ? mesh_.labels[w] : label);
    const uint64_t key = (static_cast<uint64_t>(std::min(u, w)) << 32) | std::max(u, w);
    auto [it, inserted] = crossings_.emplace(key, static_cast<uint32_t>(out.vertices.size()));
    if (inserted) {
      const double t = distance_[u] / (distance_[u] - distance_[w]);
      out.vertices.push_back(mesh_.vertices[u] + (mesh_.vertices[w] - mesh_.vertices[u]) * t);
      if (mesh_.hasLabels()) out.labels.push_back(label);
    }
    return it->second;
  }

  void addFace(uint32_t a, uint32_t b, uint32_t c) {
    if (a != b && b != c && a != c) out.triangles.push_back({a, b, c});
  }
  void addSegment(uint32_t from, uint32_t to) {
    if (from == to) return;
    // A segment and its reverse cancel: the edge lies in the plane between two kept faces.
    auto rev = segments.find({to, from});
    if (rev != segments.end()) {
      if (--rev->second == 0) segments.erase(rev);
      return;
    }
    ++segments[{from, to}];
  }

  void clip(const Triangle& t) {
    int n = 0;
    for (uint32_t v : t) n += below(v);
    if (n == 3) return addFace(keep(t[0]), keep(t[1]), keep(t[2]));
    if (n == 0) return;
    // Rotate so that the lone vertex (the below one for n = 1, the above one for n = 2) is first.
    size_t r = 0;
    while ((n == 1) != below(t[r])) ++r;
    const uint32_t i = t[r], j = t[(r + 1) % 3], k = t[(r + 2) % 3];
    if (n == 1) {
      const uint32_t xij = crossing(i, j), xik = crossing(i, k);
      addFace(keep(i), xij, xik);
      addSegment(xij, xik);
    } else {
      // i above, j and k below: the quad j, k, x(k,i), x(j,i).
      const uint32_t xki = crossing(k, i), xji = crossing(j, i);
      const uint32_t kj = keep(j), kk = keep(k);
      addFace(kj, kk, xki);
      addFace(kj, xki, xji);
      addSegment(xki, xji);
    }
  }

  Mesh out;
  std::map<std::pair<uint32_t, uint32_t>, int> segments;

 private:
  const Mesh& mesh_;
  std::vector<double> distance_;
  std::vector<uint32_t> map_;
  std::unordered_map<uint64_t, uint32_t> crossings_;
};

struct IndexLoop {
  std::vector<uint32_t> vertices;
  bool closed = true;
};

// Chains directed segments into loops (open chains where a segment has no successor).
std::vector<IndexLoop> chain(const std::map<std::pair<uint32_t, uint32_t>, int>& segments) {
  std::multimap<uint32_t, uint32_t> next;
  std::map<uint32_t, int> incoming;
  for (const auto& [seg, count] : segments)
    for (int c = 0; c < count; ++c) {
      next.emplace(seg.first, seg.second);
      ++incoming[seg.second];
    }
  std::vector<IndexLoop> loops;
  auto walk = [&](uint32_t start) {
    IndexLoop loop;
    uint32_t at = start;
    loop.vertices.push_back(at);
    for (;;) {
      auto it = next.find(at);
      if (it == next.end()) {
        loop.closed = false;
        break;
      }
      at = it->second;
      next.erase(it);
      if (at == start) break;
      loop.vertices.push_back(at);
    }
    loops.push_back(std::move(loop));
  };
  // Open chains first, from their starts (vertices with no incoming segment).
  for (const auto& [from, to] : std::multimap<uint32_t, uint32_t>(next))
    if (!incoming.count(from) && next.count(from)) walk(from);
  while (!next.empty()) walk(next.begin()->first);
  return loops;
}

// A basis (u, v) of the plane with u × v = n̂.
void planeBasis(Vec3 n, Vec3& u, Vec3& v) {
  const Vec3 nn = normalized(n);
  const Vec3 helper = std::abs(nn.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  u = normalized(cross(helper, nn));
  v = cross(nn, u);
}

}  // namespace

PlaneCut cutByPlane(const Mesh& mesh, const Plane& plane, bool cap) {
  if (!(norm(plane.normal) > 0) || !std::isfinite(norm(plane.normal)) || !std::isfinite(norm(plane.point)))
    throwUsage("cutByPlane: the plane needs a finite non-zero normal");
  Clipper clipper(mesh, plane);
  for (const Triangle& t : mesh.triangles) clipper.clip(t);
  PlaneCut result;
  const std::vector<IndexLoop> loops = chain(clipper.segments);
  Mesh& kept = clipper.out;
  for (const IndexLoop& loop : loops) {
    SectionLoop s;
    s.closed = loop.closed;
    for (uint32_t i : loop.vertices) s.points.push_back(kept.vertices[i]);
    for (size_t i = 0; i + 1 < s.points.size(); ++i) s.length += norm(s.points[i + 1] - s.points[i]);
    if (s.closed && s.points.size() > 1) s.length += norm(s.points.front() - s.points.back());
    result.sections.push_back(std::move(s));
  }
  if (cap && !loops.empty()) {
    Vec3 u, v;
    planeBasis(plane.normal, u, v);
    std::vector<std::vector<Vec2>> polygons;
    std::vector<uint32_t> index;  // concatenated loop point → kept vertex
    for (const IndexLoop& loop : loops) {
      if (!loop.closed) throwBadInput("plane cut", "cannot cap: a section is an open chain (the mesh is not closed)");
      std::vector<Vec2> poly;
      // The cap runs against the kept part's boundary.
      for (auto it = loop.vertices.rbegin(); it != loop.vertices.rend(); ++it) {
        const Vec3 p = kept.vertices[*it] - plane.point;
        poly.push_back({dot(p, u), dot(p, v)});
        index.push_back(*it);
      }
      polygons.push_back(std::move(poly));
    }
    const std::vector<Triangle> capFaces = triangulatePolygonWithHoles(polygons, "plane cut: cannot cap");
    for (const Triangle& t : capFaces) kept.triangles.push_back({index[t[0]], index[t[1]], index[t[2]]});
    result.capTriangles = capFaces.size();
  }
  result.kept = std::move(kept);
  return result;
}

}  // namespace divitor
