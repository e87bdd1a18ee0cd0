#include "core/mesh/rigid_transform.h"

#include <cmath>
#include <cstdio>

#include "core/error/error.h"

namespace divitor {

Transform Transform::fromRotationTranslation(const Mat3& r, Vec3 t) {
  Transform x;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) x(i, j) = r(i, j);
    x(i, 3) = t[i];
  }
  return x;
}

Transform Transform::translation(Vec3 t) { return fromRotationTranslation(Mat3{}, t); }

Transform Transform::rotation(Vec3 axis, double angle) {
  const Vec3 k = normalized(axis);
  const double c = std::cos(angle), s = std::sin(angle), v = 1 - c;
  Mat3 r;
  r(0, 0) = c + k.x * k.x * v;
  r(0, 1) = k.x * k.y * v - k.z * s;
  r(0, 2) = k.x * k.z * v + k.y * s;
  r(1, 0) = k.y * k.x * v + k.z * s;
  r(1, 1) = c + k.y * k.y * v;
  r(1, 2) = k.y * k.z * v - k.x * s;
  r(2, 0) = k.z * k.x * v - k.y * s;
  r(2, 1) = k.z * k.y * v + k.x * s;
  r(2, 2) = c + k.z * k.z * v;
  return fromRotationTranslation(r, {});
}

Mat3 Transform::linear() const {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = (*this)(i, j);
  return r;
}

Vec3 Transform::translationPart() const { return {(*this)(0, 3), (*this)(1, 3), (*this)(2, 3)}; }

bool Transform::isRigid(double tolerance) const {
  if ((*this)(3, 0) != 0 || (*this)(3, 1) != 0 || (*this)(3, 2) != 0 || (*this)(3, 3) != 1) return false;
  const Mat3 r = linear();
  const Mat3 rtr = r.transposed() * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(rtr(i, j) - (i == j ? 1.0 : 0.0)) > tolerance) return false;
  return std::abs(r.determinant() - 1) <= tolerance;
}

Transform Transform::rigidInverse() const {
  const Mat3 rt = linear().transposed();
  return fromRotationTranslation(rt, -(rt * translationPart()));
}

Vec3 Transform::applyToPoint(Vec3 p) const {
  return {(*this)(0, 0) * p.x + (*this)(0, 1) * p.y + (*this)(0, 2) * p.z + (*this)(0, 3),
          (*this)(1, 0) * p.x + (*this)(1, 1) * p.y + (*this)(1, 2) * p.z + (*this)(1, 3),
          (*this)(2, 0) * p.x + (*this)(2, 1) * p.y + (*this)(2, 2) * p.z + (*this)(2, 3)};
}

Vec3 Transform::applyToDirection(Vec3 d) const { return linear() * d; }

std::string Transform::describe() const {
  std::string s;
  char buf[128];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "[%.9g %.9g %.9g %.9g]", (*this)(i, 0), (*this)(i, 1), (*this)(i, 2), (*this)(i, 3));
    s += buf;
  }
  return s;
}

Transform compose(const Transform& a, const Transform& b) {
  Transform r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double v = 0;
      for (int k = 0; k < 4; ++k) v += a(i, k) * b(k, j);
      r(i, j) = v;
    }
  return r;
}

void transformMesh(Mesh& mesh, const Transform& t, const std::string& where) {
  if (t(3, 0) != 0 || t(3, 1) != 0 || t(3, 2) != 0 || t(3, 3) != 1)
    throwBadInput(where, "not an affine transform: last row must be 0 0 0 1, got " + t.describe());
  const double det = t.determinant();
  if (!std::isfinite(det) || det == 0) throwBadInput(where, "singular transform " + t.describe());
  for (Vec3& v : mesh.vertices) v = t.applyToPoint(v);
  if (det < 0)
    for (Triangle& f : mesh.triangles) std::swap(f[1], f[2]);
}

}  // namespace divitor
