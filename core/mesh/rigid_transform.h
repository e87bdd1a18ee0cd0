#pragma once
// 4×4 homogeneous transforms of patient space (row-major, column vectors: p' = M·p),
// used to set arches in occlusion and to move models into a view's frame.
#include <array>
#include <string>

#include "core/geometry/vec.h"
#include "core/mesh/mesh.h"

namespace divitor {

struct Transform {
  // Row-major; identity by default. The last row is (0, 0, 0, 1) for an affine transform.
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  double operator()(int r, int c) const { return m[static_cast<size_t>(r * 4 + c)]; }
  double& operator()(int r, int c) { return m[static_cast<size_t>(r * 4 + c)]; }

  static Transform fromRotationTranslation(const Mat3& rotation, Vec3 translation);
  static Transform translation(Vec3 t);
  // Rotation by `angle` radians about the unit `axis` through the origin (Rodrigues).
  static Transform rotation(Vec3 axis, double angle);

  Mat3 linear() const;
  Vec3 translationPart() const;
  // Determinant of the 3×3 linear part: +1 for a rotation, −1 for a mirror.
  double determinant() const { return linear().determinant(); }
  // A proper rigid motion: affine last row, RᵀR = I and det R = +1 within tolerance.
  bool isRigid(double tolerance = 1e-9) const;
  // Inverse of a rigid transform ([Rᵀ | −Rᵀt]). @pre isRigid().
  Transform rigidInverse() const;

  Vec3 applyToPoint(Vec3 p) const;
  Vec3 applyToDirection(Vec3 d) const;  // linear part only

  std::string describe() const;  // four rows, for logs and error messages
};

// (a ∘ b)(p) = a(b(p)).
Transform compose(const Transform& a, const Transform& b);

// Moves every vertex. A transform with negative determinant (a mirror) also reverses
// every face so that the mesh stays outward oriented.
// @throws BadInput (where = `where`) when the transform is not affine or is singular.
void transformMesh(Mesh& mesh, const Transform& t, const std::string& where = "transform");

}  // namespace divitor
