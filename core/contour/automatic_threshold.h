#pragma once
// The segmentation threshold when none is configured: halfway between the air peak and
// the plaster peak of the HU histogram.
#include "core/image/volume.h"

namespace divitor::contour {

struct HistogramPeaks {
  double air = 0, material = 0;
};

// The two most populated local maxima of the (lightly smoothed) histogram at least
// `minSeparation` HU apart; the lower one is air.
// @pre volume not empty. Throws BadInput (where = `where`) when no second peak exists
//      (a volume of one grey value cannot be segmented automatically).
HistogramPeaks histogramPeaks(const Volume& volume, const char* where = "volume", double minSeparation = 300);

// Midpoint of the two peaks, rounded to a half-integer so no integer HU equals it.
double automaticThreshold(const Volume& volume, const char* where = "volume");

}  // namespace divitor::contour
