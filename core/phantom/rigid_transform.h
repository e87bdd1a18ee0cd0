#pragma once
// Rotation + translation between the phantom's frames (p' = rotation·p + translation).
#include <array>
#include <cmath>
#include <numbers>

#include "core/geometry/vec.h"

namespace divitor::phantom {

struct RigidTransform {
  Mat3 rotation;  // identity by default
  Vec3 translation{};

  Vec3 apply(Vec3 p) const { return rotation * p + translation; }
  Vec3 applyToVector(Vec3 v) const { return rotation * v; }
  RigidTransform inverse() const {
    const Mat3 rt = rotation.transposed();
    return {rt, -(rt * translation)};
  }
  // (a * b).apply(p) == a.apply(b.apply(p))
  friend RigidTransform operator*(const RigidTransform& a, const RigidTransform& b) {
    return {a.rotation * b.rotation, a.rotation * b.translation + a.translation};
  }
  // Row-major 4x4 homogeneous matrix.
  std::array<double, 16> matrix() const {
    std::array<double, 16> m{};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[static_cast<size_t>(r * 4 + c)] = rotation(r, c);
      m[static_cast<size_t>(r * 4 + 3)] = translation[r];
    }
    m[15] = 1;
    return m;
  }

  static RigidTransform translationBy(Vec3 t) { return {Mat3{}, t}; }
  // The bed tilt: Ry(tiltY)·Rx(tiltX), x applied first. This order leaves the box's y
  // axis in the plane of patient y and the box's own axis, so the occlusion method's
  // Gram–Schmidt frame (Z = mark vector, Y from patient y) recovers it exactly.
  static RigidTransform tilt(double tiltXDeg, double tiltYDeg) {
    const double a = tiltXDeg * std::numbers::pi / 180, b = tiltYDeg * std::numbers::pi / 180;
    Mat3 rx, ry;
    rx.m = {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
    ry.m = {std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b)};
    return {ry * rx, {}};
  }
};

}  // namespace divitor::phantom
