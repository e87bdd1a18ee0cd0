#pragma once
// The frame the measurements are taken in: the occlusal axis (normal of the occlusal
// plane, pointing from the cast's base towards the crowns' tips), the arch curve fitted
// through the teeth' footprint centres in that plane, and per tooth the unit mesiodistal
// (distal), vestibulolingual (buccal) and crown directions.
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"
#include "core/geometry/vec.h"
#include "core/ortho/tooth_mesh.h"

namespace divitor::ortho {

struct OcclusalAxis {
  Vec3 crown{0, 0, 1};  // unit, from the base towards the crowns' tips
  std::string source;   // "given" | "fitted to the cusp tips" | "fitted to the cervical cuts" |
                        // "fitted to the cervical faces' normals"
  int iterations = 0;   // fitting passes
};

// Area-weighted centroid of a mesh's surface (its first vertex when the area is 0).
// Pre: the mesh has vertices.
Vec3 surfaceCentroid(const Mesh& mesh);

// The crown side of an axis: a crown narrows towards its tip, so its surface centroid lies
// nearer its cervical end. Returns +axis or -axis. Pre: axis non-zero, teeth non-empty.
Vec3 crownSide(const std::vector<ToothMesh>& teeth, Vec3 axis);

// The occlusal axis: `given` (either sign, e.g. the occlusion correction's box axis) used
// as it is (only its sign is chosen from the teeth), or fitted from +z: the plane through
// the teeth' cervical cuts (where a segmented crown leaves the cast: the flat faces of the
// tooth meshes facing away from the crown), refitted until it settles. With fewer than 3
// teeth spread over the plane, the area-weighted mean normal of those faces.
// Pre: teeth non-empty, each mesh with triangles.
OcclusalAxis fitOcclusalAxis(const std::vector<ToothMesh>& teeth, std::optional<Vec3> given);

// Per tooth directions, unit and mutually perpendicular.
struct ToothDirections {
  Vec3 distal, buccal, crown;
};

// The arch curve: in the occlusal plane with coordinates u (across the arch, towards the
// patient's left) and w (perpendicular), the least-squares polynomial w(u) of degree
// min(4, n-1) through the n footprint centres (a 4th-order polynomial is the usual dental
// arch form fit; an exact parabola is reproduced). Distal = the curve's tangent at the
// tooth, pointing away from the midline (towards -u for quadrants 1 and 4, the patient's
// right); buccal = in the plane, perpendicular to it, away from the side the arch curve
// opens to (its concave side; posterior, +y in LPS, when the curve is straight).
// Pre: centres.size() == fdis.size() > 0; crown unit.
std::vector<ToothDirections> archDirections(const std::vector<Vec3>& centres, const std::vector<int>& fdis, Vec3 crown);

// The arch directions the measurements use: the curve through the surface centroids, then
// refitted twice through the footprint centres it gives (tooth_landmarks.h).
// Pre: meshes.size() == fdis.size() > 0, each mesh with vertices; crown unit.
std::vector<ToothDirections> refinedArchDirections(const std::vector<const Mesh*>& meshes, const std::vector<int>& fdis,
                                                   Vec3 crown);

}  // namespace divitor::ortho
