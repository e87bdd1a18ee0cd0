#pragma once
// Connected components of a mesh (faces joined through shared vertices).
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

struct FaceComponents {
  size_t count = 0;
  std::vector<uint32_t> ofFace;  // component number per face, 0..count−1, in order of first face
};

FaceComponents faceComponents(const Mesh& mesh);

// One mesh per component (vertices renumbered, labels kept), in component order.
std::vector<Mesh> splitComponents(const Mesh& mesh);

// Disjoint-set forest with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n);
  uint32_t find(uint32_t x);
  void unite(uint32_t a, uint32_t b);

 private:
  std::vector<uint32_t> parent_, size_;
};

}  // namespace divitor
