#pragma once
// Complex division (1 → M, M > 2): the father's medial axis gives the places where it is
// narrowest; the inscribed circle of minimal radius whose chord (between the circle's
// two contact points on opposite sides) separates the children cuts the father, and so
// on in each part that still holds more than one child, M−1 cuts in all.
#include <optional>
#include <vector>

#include "core/surface/loop_cut.h"
#include "core/surface/simple_division.h"

namespace divitor::surface {

// @pre as simpleDivision, with children.size() >= 2.
// @return one part per child; nullopt when some part cannot be separated.
std::optional<Division> complexDivision(const std::vector<Vec2>& father, const std::vector<const std::vector<Vec2>*>& obstacles,
                                        const std::vector<contour::Region>& children, const DivisionOptions& options);

}  // namespace divitor::surface
