#pragma once
// Air trapped in the plaster: spheres wholly inside a host solid (the base, a crown's
// column), at least kBubbleMargin from its surface, the needle and each other. The true surface excludes them (a
// reconstruction must not give trapped air a surface); ground-truth.json lists them.
#include <cstdint>
#include <string>
#include <vector>

#include "core/phantom/needles.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

constexpr double kBubbleMargin = 0.8;  // mm of plaster around every bubble

// Deterministic for (seed, label). Radii 0.5–1.1 mm (times radiusScale), appended to
// `bubbles` and clear of those already there.
void placeBubbles(const Solid& host, const ReferenceMark& mark, int count, uint64_t seed, const std::string& label,
                  std::vector<Sphere>& bubbles, double radiusScale = 1);

}  // namespace divitor::phantom
