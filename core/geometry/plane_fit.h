#pragma once
// Least-squares planes through point sets, and the symmetric 3x3 eigen problem under them.
#include <array>
#include <optional>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor {

// Eigenvalues in increasing order and their unit eigenvectors (cyclic Jacobi).
struct SymmetricEigen {
  std::array<double, 3> values{};
  std::array<Vec3, 3> vectors{};
};
SymmetricEigen symmetricEigen(std::array<std::array<double, 3>, 3> a);

struct FittedPlane {
  Vec3 centroid, normal;  // unit normal, sign arbitrary
  double rms = 0;         // root mean square distance of the points to the plane
  double extent = 0;      // root mean square spread of the points along their narrower in-plane axis
};

// The plane minimising the squared distances of the points; nullopt for fewer than three
// points or points that lie along a line (extent below minExtent): no plane is defined.
std::optional<FittedPlane> fitPlane(const std::vector<Vec3>& points, double minExtent);

}  // namespace divitor
