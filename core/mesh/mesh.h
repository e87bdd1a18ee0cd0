#pragma once
// An indexed triangle mesh: plain data, the type every geometry stage produces and consumes.
// Coordinates are millimetres in patient space (DICOM LPS). A triangle (a, b, c) is
// counter-clockwise seen from outside: its normal (b−a)×(c−a) points out of the solid.
// Algorithms over it are free functions, one per file (weld.h, validate.h, stl.h, ...).
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor {

using Triangle = std::array<uint32_t, 3>;

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  // Optional per-vertex integer label (e.g. FDI tooth number, 0 = none). Either empty or
  // one entry per vertex; written as the PLY vertex property "label".
  std::vector<int32_t> labels;

  bool hasLabels() const { return !labels.empty(); }
};

// A point sample with optional normals (e.g. the phantom's true-surface.ply).
// normals is either empty or one entry per point.
struct PointCloud {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
};

}  // namespace divitor
