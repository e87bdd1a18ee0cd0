#pragma once
// Closed iso-contours of a grey-value image with sub-pixel positions: marching squares
// (Lorensen & Cline's marching cubes in 2D) with linear interpolation along cell edges.
#include <cstdint>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::contour {

// A grey image, row-major, `width` samples per row; pixel (x, y) is a sample at the
// pixel centre, so contour coordinates are in pixel units with (0,0) the first centre.
struct GreyImage {
  const float* values = nullptr;
  int width = 0, height = 0;
};
struct GreyImage16 {
  const int16_t* values = nullptr;
  int width = 0, height = 0;
};

// Boundaries between material (value > iso) and the rest. Each crossed cell edge gives one
// point by linear interpolation of the two samples; the ambiguous saddle cell is resolved
// by the average of its four corners (the cell-centre value), the same way in every cell,
// so the loops never cross. Outside the image counts as not material (the crossing sits
// half a pixel beyond the last sample), so every loop is closed.
// Loops run with material on their left (counter-clockwise outer boundaries in x/y).
// @pre values holds width*height finite samples; width, height >= 1. For exact results
//      pass an iso that no sample equals (e.g. a half-integer for integer HU).
std::vector<std::vector<Vec2>> isoContours(const GreyImage& image, double iso);
std::vector<std::vector<Vec2>> isoContours(const GreyImage16& image, double iso);

}  // namespace divitor::contour
