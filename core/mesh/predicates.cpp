#include "core/mesh/predicates.h"

#include <cmath>
#include <vector>

namespace divitor {

namespace {

// An expansion: a sum of non-overlapping doubles in increasing magnitude whose exact sum
// is the value (Shewchuk §2).
using Expansion = std::vector<double>;

constexpr double kEpsilon = 0x1p-53;  // half an ulp of 1
constexpr double kOrient2dBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;
constexpr double kOrient3dBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;

void twoSum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

void twoProduct(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

Expansion difference(double a, double b) {
  double x = 0, y = 0;
  twoSum(a, -b, x, y);
  return {y, x};
}

// GROW-EXPANSION with zero elimination.
Expansion grow(const Expansion& e, double b) {
  Expansion h;
  h.reserve(e.size() + 1);
  double q = b;
  for (double ei : e) {
    double sum = 0, err = 0;
    twoSum(q, ei, sum, err);
    if (err != 0) h.push_back(err);
    q = sum;
  }
  if (q != 0 || h.empty()) h.push_back(q);
  return h;
}

Expansion add(const Expansion& e, const Expansion& f) {
  Expansion h = e;
  for (double fi : f) h = grow(h, fi);
  return h;
}

Expansion negate(Expansion e) {
  for (double& v : e) v = -v;
  return e;
}

Expansion scale(const Expansion& e, double b) {
  Expansion h{0.0};
  for (double ei : e) {
    double x = 0, y = 0;
    twoProduct(ei, b, x, y);
    h = grow(grow(h, y), x);
  }
  return h;
}

Expansion multiply(const Expansion& e, const Expansion& f) {
  Expansion h{0.0};
  for (double fi : f) h = add(h, scale(e, fi));
  return h;
}

double signOf(const Expansion& e) {
  for (auto it = e.rbegin(); it != e.rend(); ++it)
    if (*it != 0) return *it;
  return 0;
}

double orient2dExact(Vec2 a, Vec2 b, Vec2 c) {
  const Expansion acx = difference(a.x, c.x), bcy = difference(b.y, c.y);
  const Expansion acy = difference(a.y, c.y), bcx = difference(b.x, c.x);
  return signOf(add(multiply(acx, bcy), negate(multiply(acy, bcx))));
}

double orient3dExact(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const Expansion adx = difference(a.x, d.x), ady = difference(a.y, d.y), adz = difference(a.z, d.z);
  const Expansion bdx = difference(b.x, d.x), bdy = difference(b.y, d.y), bdz = difference(b.z, d.z);
  const Expansion cdx = difference(c.x, d.x), cdy = difference(c.y, d.y), cdz = difference(c.z, d.z);
  const Expansion m1 = add(multiply(bdx, cdy), negate(multiply(cdx, bdy)));
  const Expansion m2 = add(multiply(cdx, ady), negate(multiply(adx, cdy)));
  const Expansion m3 = add(multiply(adx, bdy), negate(multiply(bdx, ady)));
  return signOf(add(add(multiply(adz, m1), multiply(bdz, m2)), multiply(cdz, m3)));
}

}  // namespace

double orient2d(Vec2 a, Vec2 b, Vec2 c) {
  const double detLeft = (a.x - c.x) * (b.y - c.y);
  const double detRight = (a.y - c.y) * (b.x - c.x);
  const double det = detLeft - detRight;
  const double bound = kOrient2dBound * (std::abs(detLeft) + std::abs(detRight));
  if (det > bound || -det > bound) return det;
  return orient2dExact(a, b, c);
}

double orient3d(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const double adx = a.x - d.x, bdx = b.x - d.x, cdx = c.x - d.x;
  const double ady = a.y - d.y, bdy = b.y - d.y, cdy = c.y - d.y;
  const double adz = a.z - d.z, bdz = b.z - d.z, cdz = c.z - d.z;
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  const double bound = kOrient3dBound * permanent;
  if (det > bound || -det > bound) return det;
  return orient3dExact(a, b, c, d);
}

}  // namespace divitor
