#pragma once
// Virtual cut: a mesh clipped by a plane, the cut capped or left open, and the section
// polylines where the plane meets the surface.
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

struct Plane {
  Vec3 point;   // any point of the plane
  Vec3 normal;  // points to the side that is cut away; need not be unit length
};

struct SectionLoop {
  std::vector<Vec3> points;  // in order, the first point not repeated at the end
  bool closed = true;        // false for an open chain (the mesh had a hole there)
  double length = 0;         // mm, including the closing segment of a closed loop
};

struct PlaneCut {
  // The part where (x − point)·normal < 0, with vertices on the plane kept where they
  // bound kept faces. Labels follow the vertices they come from (the label of an edge's
  // below-plane end for new vertices).
  Mesh kept;
  // Where the plane meets the surface, oriented along the kept part's boundary.
  std::vector<SectionLoop> sections;
  size_t capTriangles = 0;
};

// @pre normal is non-zero and finite. For a cap the mesh must be closed and outward
//      oriented so that the section loops bound the cap (outer loops counter-clockwise
//      seen from the normal, holes clockwise).
// @throws BadInput (where = "plane cut") when cap is requested and a section is open or
//      the loops cannot be triangulated (e.g. an inward or non-closed mesh).
PlaneCut cutByPlane(const Mesh& mesh, const Plane& plane, bool cap);

}  // namespace divitor
