#pragma once
// One segmented tooth: the type the tooth grid stage (tooth_segmentation.h) produces and
// the measurements (measurements.h) consume.
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor::ortho {

struct ToothMesh {
  int fdi = 0;  // FDI ISO 3950 two-digit number: 11-18, 21-28 upper; 31-38, 41-48 lower
  Mesh mesh;    // closed, outward oriented, in the arch's patient frame (DICOM LPS mm)
};

}  // namespace divitor::ortho
