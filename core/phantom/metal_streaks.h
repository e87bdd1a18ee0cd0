#pragma once
// Metal streak artefacts of a CT slice. A ray through metal is attenuated beyond what the
// reconstruction's linear model expects (beam hardening, photon starvation), so the
// sinogram is inconsistent on the rays through metal; filtered back-projection smears
// each such ray's error back along its whole line as a thin streak with the ramp filter's
// response across it: a core of one sign flanked by the opposite (zero mean). Modelled
// per slice: through the centre of every metal cross-section, `count` lines at angles
// drawn once per metal part (the most inconsistent projections), alternately bright and
// dark, of peak `amplitude` HU and width the part's radius; and a dark line through
// every pair of metal cross-sections of the slice (the rays through both are the most
// hardened). Constant along each line, as a back-projected ray is.
#include <cstdint>
#include <span>
#include <vector>

#include "core/phantom/voxeliser.h"

namespace divitor::phantom {

struct StreakLine {
  Vec2 point, direction;  // patient x-y of the slice, direction unit
  double amplitude = 0;   // HU at the line, signed
  double width = 0.5;     // mm, the profile's scale across the line
};

// The streak lines of slice k of the grid from the metal of the casts whose variation
// has metalStreakHu > 0 (none otherwise).
std::vector<StreakLine> metalStreakLines(const VoxelGrid& grid, int k, const std::vector<PlacedCast>& casts, uint64_t seed);

// Adds the lines' profiles to the slice (rows along +y, columns along +x).
void addMetalStreaks(std::span<float> slice, const VoxelGrid& grid, const std::vector<StreakLine>& lines);

}  // namespace divitor::phantom
