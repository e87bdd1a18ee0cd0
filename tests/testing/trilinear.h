#pragma once
// A volume's grey value at a patient point, trilinear between the voxel centres (axis-
// aligned volumes: origin + index·spacing); NaN outside the voxel lattice. Tests score
// iso-surfaces and partial volume with it.
#include <cmath>

#include "core/image/volume.h"

namespace divitor::testing {

inline double trilinear(const Volume& v, Vec3 p) {
  const double fi = (p.x - v.origin.x) / v.spacing.x, fj = (p.y - v.origin.y) / v.spacing.y,
               fk = (p.z - v.origin.z) / v.spacing.z;
  const int i = static_cast<int>(std::floor(fi)), j = static_cast<int>(std::floor(fj)), k = static_cast<int>(std::floor(fk));
  if (i < 0 || j < 0 || k < 0 || i + 1 >= v.size[0] || j + 1 >= v.size[1] || k + 1 >= v.size[2]) return NAN;
  const double a = fi - i, b = fj - j, c = fk - k;
  double s = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di)
        s += v.at(i + di, j + dj, k + dk) * (di ? a : 1 - a) * (dj ? b : 1 - b) * (dk ? c : 1 - c);
  return s;
}

}  // namespace divitor::testing
