#pragma once
// Pairs of faces of a mesh that intersect other than along the edges and corners they share.
#include <cstdint>
#include <utility>
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

struct SelfIntersections {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;  // face indices, first < second
  bool truncated = false;                            // stopped at maxPairs
};

// Exact test (triangle_intersection.h) over candidate pairs from a uniform grid of
// bounding boxes. Faces that share a vertex only intersect if they meet elsewhere;
// faces sharing an edge only if they fold onto each other; two faces on the same three
// vertices always do. Degenerate faces (weld.h isDegenerateTriangle) are skipped: the
// validation reports them on their own.
// groups (optional, one per face): faces of one group are not tested against each other
// (a surface built in pieces, each known to be clean on its own).
// Two faces of `mesh` meet other than along the edges and corners they share (the test
// findSelfIntersections applies to each candidate pair). @pre both faces non-degenerate.
bool facesIntersect(const Mesh& mesh, const Triangle& a, const Triangle& b);

SelfIntersections findSelfIntersections(const Mesh& mesh, size_t maxPairs = 1000,
                                        const std::vector<uint32_t>* groups = nullptr);

}  // namespace divitor
