#pragma once
// A band: the strip of triangles joining two closed contours of consecutive layers.
// Both tilers (adaptive and optimal) describe a band as a monotone path on the toroidal
// m×n graph of Fuchs, Kedem & Uselton (1977): every step either advances on the lower
// loop P (a triangle using one edge of P) or on the upper loop Q (one edge of Q).
#include <array>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::surface {

// Indices into the concatenation P (0..m-1) then Q (m..m+n-1).
using BandTriangle = std::array<int, 3>;

struct BandPath {
  int startP = 0, startQ = 0;
  std::vector<char> steps;  // 'p' or 'q'; exactly m 'p' and n 'q'
};

// Triangles of a path, oriented so that with P below Q and both loops running the same
// way (counter-clockwise around material), normals point away from the material:
// a p-step at (i, j) is (p_i, p_i+1, q_j), a q-step is (q_j+1, q_j, p_i).
std::vector<BandTriangle> bandTriangles(const BandPath& path, int m, int n);

// Sum of triangle areas in 3D with P at height zp and Q at zq.
double bandArea(const std::vector<Vec2>& p, double zp, const std::vector<Vec2>& q, double zq,
                const std::vector<BandTriangle>& triangles);

}  // namespace divitor::surface
