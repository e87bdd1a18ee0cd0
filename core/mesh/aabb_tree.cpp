#include "core/mesh/aabb_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/mesh/closest_point.h"

namespace divitor {

namespace {
constexpr uint32_t kLeafSize = 4;

double boxDistance2(Vec3 p, Vec3 lo, Vec3 hi) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0);
    d += e * e;
  }
  return d;
}
}  // namespace

AabbTree::AabbTree(const Mesh& mesh) {
  corners_.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) corners_.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  build();
}

AabbTree::AabbTree(const std::vector<Vec3>& points) {
  corners_.reserve(points.size());
  for (const Vec3& p : points) corners_.push_back({p, p, p});
  build();
}

void AabbTree::build() {
  original_.resize(corners_.size());
  std::iota(original_.begin(), original_.end(), 0u);
  if (corners_.empty()) return;
  std::vector<Vec3> centroids(corners_.size());
  for (size_t i = 0; i < corners_.size(); ++i) centroids[i] = (corners_[i][0] + corners_[i][1] + corners_[i][2]) / 3.0;
  nodes_.reserve(2 * corners_.size() / kLeafSize + 1);
  buildNode(0, static_cast<uint32_t>(corners_.size()), centroids);
  // Put the primitives in tree order so that leaves read contiguous memory.
  std::vector<std::array<Vec3, 3>> ordered(corners_.size());
  for (size_t i = 0; i < original_.size(); ++i) ordered[i] = corners_[original_[i]];
  corners_ = std::move(ordered);
}

uint32_t AabbTree::buildNode(uint32_t first, uint32_t count, std::vector<Vec3>& centroids) {
  const auto index = static_cast<uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Node node;
  node.lo = node.hi = corners_[original_[first]][0];
  for (uint32_t i = first; i < first + count; ++i)
    for (const Vec3& c : corners_[original_[i]])
      for (int k = 0; k < 3; ++k) {
        node.lo[k] = std::min(node.lo[k], c[k]);
        node.hi[k] = std::max(node.hi[k], c[k]);
      }
  if (count <= kLeafSize) {
    node.first = first;
    node.count = count;
    nodes_[index] = node;
    return index;
  }
  // Median split of the centroids along the box's longest axis.
  const Vec3 size = node.hi - node.lo;
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  const uint32_t half = count / 2;
  std::nth_element(original_.begin() + first, original_.begin() + first + half, original_.begin() + first + count,
                   [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  node.left = buildNode(first, half, centroids);
  node.right = buildNode(first + half, count - half, centroids);
  nodes_[index] = node;
  return index;
}

AabbTree::Hit AabbTree::closest(Vec3 p) const {
  Hit best;
  double best2 = std::numeric_limits<double>::infinity();
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (boxDistance2(p, n.lo, n.hi) >= best2) continue;
    if (n.count > 0) {
      for (uint32_t i = n.first; i < n.first + n.count; ++i) {
        const auto& t = corners_[i];
        const Vec3 q = closestPointOnTriangle(p, t[0], t[1], t[2]);
        const double d2 = dot(p - q, p - q);
        if (d2 < best2) {
          best2 = d2;
          best.point = q;
          best.primitive = original_[i];
        }
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const Node& l = nodes_[n.left];
    const Node& r = nodes_[n.right];
    const bool leftNearer = boxDistance2(p, l.lo, l.hi) <= boxDistance2(p, r.lo, r.hi);
    stack[top++] = leftNearer ? n.right : n.left;
    stack[top++] = leftNearer ? n.left : n.right;
  }
  best.distance = std::sqrt(best2);
  return best;
}

}  // namespace divitor
