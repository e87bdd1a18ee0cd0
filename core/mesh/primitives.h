#pragma once
// Closed analytic shapes as meshes, outward oriented: test fixtures with known answers
// (area, volume, genus) and simple geometry for phantoms.
#include "core/mesh/mesh.h"

namespace divitor {

// Axis-aligned box [min, max], 12 triangles.
Mesh makeBox(Vec3 min, Vec3 max);
// UV sphere: `rings` ≥ 2 latitude bands and `segments` ≥ 3 longitude steps, poles single vertices.
// Vertices lie on the sphere, so the mesh is inscribed (its volume is slightly smaller).
Mesh makeUvSphere(Vec3 centre, double radius, int rings, int segments);
// Torus around the z axis through `centre`: tube radius r around a circle of radius R > r.
Mesh makeTorus(Vec3 centre, double R, double r, int majorSegments, int minorSegments);

}  // namespace divitor
