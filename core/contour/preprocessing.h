#pragma once
// Slice preprocessing named by the render batch file: brightness/contrast, smoothing,
// rotation (OpenCV), applied to the grey values before segmentation.
#include <vector>

namespace divitor::contour {

struct Preprocessing {
  double contrast = 1.0;    // v' = contrast·v + brightness (HU)
  double brightness = 0.0;
  double smoothingSigma = 0.0;  // Gaussian sigma in pixels; 0 = none
  double rotationDegrees = 0.0;  // counter-clockwise about the image centre; 0 = none
  bool isIdentity() const { return contrast == 1.0 && brightness == 0.0 && smoothingSigma == 0.0 && rotationDegrees == 0.0; }
};

// @pre values.size() == width*height, width, height >= 1, smoothingSigma >= 0.
// Rotation fills uncovered pixels with the image's minimum (air).
std::vector<float> preprocessSlice(const float* values, int width, int height, const Preprocessing& p);

}  // namespace divitor::contour
