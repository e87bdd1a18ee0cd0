#pragma once
// The undirected edges of a mesh with the faces that use them: the adjacency that
// orientation, components and validation walk.
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

struct EdgeUse {
  uint32_t face;
  uint8_t corner;  // when built: the edge ran from triangle[corner] to triangle[(corner+1)%3]
};

struct MeshEdge {
  uint32_t a, b;  // a < b
  std::vector<EdgeUse> uses;
};

// Every undirected edge once, sorted by (a, b). Faces with repeated indices contribute
// their non-degenerate edges only.
std::vector<MeshEdge> buildEdges(const Mesh& mesh);

// True when the face (as it is now) traverses the edge from its smaller to its larger vertex.
bool runsForward(const Mesh& mesh, const MeshEdge& edge, const EdgeUse& use);

}  // namespace divitor
