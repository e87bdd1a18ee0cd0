#pragma once
// Segmentation of a volume into the method's container: per slice, optional
// preprocessing, sub-pixel iso-contours at the threshold, nesting, removal of
// trapped-air holes and specks below a configured area, curvature-adaptive resampling.
#include <optional>
#include <vector>

#include "core/contour/adaptive_resampling.h"
#include "core/contour/contour.h"
#include "core/contour/preprocessing.h"
#include "core/image/volume.h"

namespace divitor::contour {

struct SliceContourOptions {
  std::optional<double> thresholdHu;  // material = HU above it; none = automatic (histogram peaks)
  Preprocessing preprocessing;
  double minHoleArea = 4.0;     // mm²: smaller holes are trapped air, filled
  double minOuterArea = 0.3;    // mm²: smaller islands are noise, removed (a needle mark is ~1 mm²)
  // Resampling tolerance and spacings are in pixels of the slice (scaled by the pixel spacing).
  ResamplingOptions resampling{0.1, 0.5, 4.0, 1.5, 6};
  int threads = 0;  // 0 = hardware concurrency
};

// Drops contours smaller than the given areas together with everything nested in them,
// and renumbers the parents.
Layer withoutSmallContours(const Layer& layer, double minHoleArea, double minOuterArea);

struct SliceContours {
  Container container;   // points in mm in the slice plane: x = i·spacing.x, y = j·spacing.y, z = k·spacing.z
  double isoValue = 0;   // the iso value used (a half-integer HU)
  // Slices on a flat face, contoured again below the face's noise (slice_contours.cpp).
  std::vector<int> faceSlices;
};

// @pre volume has at least one slice. The threshold t becomes the iso value ceil(t) − 0.5
//      (material = HU ≥ t for integer t) so no sample equals it.
SliceContours sliceContours(const Volume& volume, const SliceContourOptions& options);

}  // namespace divitor::contour
