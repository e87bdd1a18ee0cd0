#pragma once
// Air trapped in the plaster: spheres wholly inside the base, at least kBubbleMargin
// from its surface, the needle and each other. The true surface excludes them (a
// reconstruction must not give trapped air a surface); ground-truth.json lists them.
#include <cstdint>
#include <vector>

#include "core/phantom/needles.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

constexpr double kBubbleMargin = 0.8;  // mm of plaster around every bubble

// Deterministic for (seed, label). Radii 0.5–1.1 mm.
std::vector<Sphere> placeBubbles(const ArchBand& base, const ReferenceMark& mark, int count, uint64_t seed,
                                 const char* label);

}  // namespace divitor::phantom
