#pragma once
// One series holding both casts: the lab's box holds the maxillary and mandible apart
// along the bed axis, so the volume has two plaster blocks separated by a slab of slices
// with no plaster. The split is the middle of that slab.
#include <optional>

#include "core/image/volume.h"

namespace divitor::ingest {

struct AirGapOptions {
  double materialHu = -400;       // a voxel at or above this is material (plaster, metal), below is air
  double emptyFraction = 0.0005;  // a slice with at most this fraction of material voxels is empty (noise)
  int minGapSlices = 2;           // a thinner run of empty slices is not a gap between casts
  int minBlockSlices = 3;         // each cast must span at least this many non-empty slices
};

struct AirGap {
  int firstEmpty = 0, lastEmpty = 0;  // the slab of empty slices (inclusive)
  int splitSlice = 0;                 // middle of the slab: slices < split are one cast, >= split the other
  // Which cast lies at the low-k side: the one whose centre is lower along patient S (+z
  // in LPS) is the mandible, the upper one the maxillary.
  bool lowSideIsMandible = true;
};

// The widest run of empty slices that has a cast on both sides; nullopt when there is none.
std::optional<AirGap> findAirGap(const Volume& volume, const AirGapOptions& options = {});

}  // namespace divitor::ingest
