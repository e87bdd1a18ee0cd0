#pragma once
// A bounding-volume hierarchy of axis-aligned boxes over triangles (or points, as
// triangles with three equal corners), answering closest-point queries.
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

class AabbTree {
 public:
  // Copies the geometry; the mesh may go away afterwards. Faces with out-of-range
  // indices are a precondition violation.
  explicit AabbTree(const Mesh& mesh);
  explicit AabbTree(const std::vector<Vec3>& points);

  struct Hit {
    double distance = 0;  // Euclidean, mm
    Vec3 point;           // closest point on the surface
    uint32_t primitive = 0;  // face (or point) index
  };
  // @pre the tree is not empty.
  Hit closest(Vec3 p) const;
  bool empty() const { return corners_.empty(); }

 private:
  struct Node {
    Vec3 lo, hi;
    uint32_t first = 0, count = 0;  // leaf: primitives [first, first+count)
    uint32_t left = 0, right = 0;   // inner node: children
  };
  void build();
  uint32_t buildNode(uint32_t first, uint32_t count, std::vector<Vec3>& centroids);

  std::vector<std::array<Vec3, 3>> corners_;  // reordered primitives
  std::vector<uint32_t> original_;             // original index of each reordered primitive
  std::vector<Node> nodes_;
};

}  // namespace divitor
