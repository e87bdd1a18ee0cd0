#pragma once
// Mesh clean-up: merging coincident vertices and dropping faces that carry no surface.
#include <cstddef>

#include "core/mesh/mesh.h"

namespace divitor {

struct WeldStatistics {
  size_t mergedVertices = 0;     // vertices replaced by an earlier one
  size_t degenerateFaces = 0;    // removed: a repeated index, or zero area (collinear corners)
  size_t duplicateFaces = 0;     // removed: the same three vertices as an earlier face (any order)
  size_t unusedVertices = 0;     // removed: referenced by no face
};

// Merges vertices within `tolerance` of an earlier vertex (0: bit-identical positions),
// with a spatial hash of cell size `tolerance`; the first vertex of a cluster is kept
// (greedy: a chain of points each closer than tolerance to the next may merge into
// several vertices). Labels follow their vertex. Faces are not touched.
// @pre tolerance >= 0 and finite.
WeldStatistics weldVertices(Mesh& mesh, double tolerance = 0);

// Removes faces with a repeated index or three exactly collinear corners, and faces with
// the same vertex set as an earlier face.
WeldStatistics removeDegenerateAndDuplicateFaces(Mesh& mesh);

// Drops vertices no face references and renumbers the faces.
size_t removeUnusedVertices(Mesh& mesh);

// weldVertices, then removeDegenerateAndDuplicateFaces, then removeUnusedVertices.
WeldStatistics cleanMesh(Mesh& mesh, double tolerance = 0);

// Exact test: the corners are the same point or on one line.
bool isDegenerateTriangle(Vec3 a, Vec3 b, Vec3 c);

}  // namespace divitor
