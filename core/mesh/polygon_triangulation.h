#pragma once
// Triangulation of a planar region bounded by closed loops (a polygon with holes), without
// new vertices: the caps of a reconstructed arch and of a plane cut.
#include <string>
#include <vector>

#include "core/geometry/vec.h"
#include "core/mesh/mesh.h"

namespace divitor {

// Triangulates the region bounded by `loops` by ear clipping with hole bridging
// (Eberly, "Triangulation by ear clipping"; the linked-list and z-order scheme of
// Mapbox earcut).
//
// @pre every loop has at least 3 points, no repeated closing point, non-zero area;
//      outer boundaries are counter-clockwise (positive signed area), holes clockwise;
//      loops neither cross themselves nor each other, and no two points coincide.
//      Nesting may be any depth (an island inside a hole inside an outer boundary):
//      each hole belongs to the smallest outer loop that contains it.
// @return counter-clockwise triangles whose indices number the points of all loops in
//      order (loop 0's points are 0..n0−1, loop 1's n0..n0+n1−1, ...). Every loop edge
//      (p[i], p[i+1]) is an edge of exactly one triangle, in the loop's direction, so a
//      cap stitched to walls that use the same points in the opposite direction closes
//      the surface. Collinear points are kept (no T-junctions).
// @throws BadInput (where = `where`) for a loop with fewer than 3 points, zero area or a
//      non-finite coordinate, a hole that lies in no outer loop, or loops that turn out
//      not to bound a simple region (the triangle count n + 2h − 2 is not reached).
std::vector<Triangle> triangulatePolygonWithHoles(const std::vector<std::vector<Vec2>>& loops,
                                                  const std::string& where = "polygon");

// Signed area of a closed loop (positive when counter-clockwise).
double signedArea(const std::vector<Vec2>& loop);

}  // namespace divitor
