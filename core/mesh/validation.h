#pragma once
// What a mesh is, topologically and geometrically: the checks every final mesh passes
// (closed, 2-manifold, consistently oriented outward, no degenerate faces, no self-intersections).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "core/mesh/mesh.h"

namespace divitor {

struct MeshReport {
  size_t vertices = 0;            // referenced by at least one face
  size_t unreferencedVertices = 0;
  size_t faces = 0;
  size_t edges = 0;               // undirected
  size_t boundaryEdges = 0;       // used by one face
  size_t nonManifoldEdges = 0;    // used by three or more faces
  size_t nonManifoldVertices = 0; // the faces around the vertex form more than one fan
  size_t inconsistentEdges = 0;   // two faces run along the edge in the same direction
  size_t degenerateFaces = 0;     // repeated index or collinear corners
  size_t invalidIndices = 0;      // faces indexing past the vertex array
  size_t components = 0;          // connected through shared vertices
  std::optional<size_t> selfIntersectingPairs;  // absent when not checked
  bool selfIntersectionsTruncated = false;
  int64_t eulerCharacteristic = 0;  // V − E + F over referenced vertices
  double area = 0;                  // mm²
  double volume = 0;                // signed, mm³: positive for a closed outward surface

  bool closed() const { return boundaryEdges == 0 && nonManifoldEdges == 0 && invalidIndices == 0; }
  bool manifold() const { return nonManifoldEdges == 0 && nonManifoldVertices == 0 && invalidIndices == 0; }
  bool consistentlyOriented() const { return inconsistentEdges == 0; }
  // Sum of the components' genera, defined for a closed orientable 2-manifold: Σ(2 − χᵢ)/2.
  std::optional<int64_t> genus() const;
  // Closed, manifold, consistently oriented, positive volume, no degenerate face, no
  // self-intersection (when checked).
  bool valid() const;
  // One line per fact, for logs and the CLI.
  std::string describe() const;
};

struct ValidationOptions {
  bool checkSelfIntersections = true;
  size_t maxIntersectingPairs = 1000;
};

// Never throws on a bad mesh: out-of-range indices are counted, not followed.
MeshReport validateMesh(const Mesh& mesh, const ValidationOptions& options = {});

}  // namespace divitor
