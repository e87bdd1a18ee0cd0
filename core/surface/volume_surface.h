#pragma once
// The whole reconstruction of one volume: slice contours (core/contour) then the
// contour-stack surface, placed in patient space.
#include "core/contour/slice_contours.h"
#include "core/image/volume.h"
#include "core/surface/contour_stack_surface.h"

namespace divitor::surface {

struct VolumeSurfaceOptions {
  contour::SliceContourOptions contours;
  StackSurfaceOptions surface;
  int threads = 0;  // applied to both stages when > 0
};

struct VolumeSurface {
  Mesh mesh;  // patient space (mm, LPS), triangles counter-clockwise seen from outside
  StackSurfaceStats stats;
  double isoValue = 0;
  size_t faceSlices = 0;  // slices on a flat face, contoured again (contour/slice_contours.h)
  double contourSeconds = 0, surfaceSeconds = 0;
};

// @pre volume with at least one slice, hu.size() == voxelCount().
// Division chord spacing and overlap line spacing default from the pixel spacing
// (1 pixel each) when left at their defaults. Without a face estimator in the options, the
// flat faces are placed from the grey values (face_offset.h) between the histogram's air
// and material peaks.
VolumeSurface surfaceFromVolume(const Volume& volume, const VolumeSurfaceOptions& options = {});

}  // namespace divitor::surface
