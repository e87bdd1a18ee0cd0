#pragma once
// A phantom arch in the occlusal frame (mm; x towards the patient's left, y posterior,
// z superior, as DICOM LPS; the occlusal plane is z = 0): the parabola the crowns'
// footprint centres follow and the 14 teeth placed along it, each touching its
// neighbours (crowns interpenetrate by contactOverlap along the line of their centres,
// so that their contours merge low down and split towards the cusps).
#include <cstdint>
#include <vector>

#include "core/phantom/solid_primitives.h"
#include "core/phantom/tooth_shapes.h"

namespace divitor::phantom {

struct ArchParameters {
  Parabola curve;              // tooth curve; xEnd is set when the base is built
  double faceZ = 0;            // the base face the crowns stand on
  double up = 1;               // direction the crowns rise (+1 mandible, -1 maxillary)
  double contactOverlap = 0.1; // mm, along the line joining neighbouring centres
};

// Fixed arch shapes: maxillary y = 0 + 0.05·x², mandible y = 1.5 + 0.055·x² (inside the
// upper arch: overjet); base faces at z = +9.5 (maxillary) and -9.5 (mandible).
ArchParameters archParameters(Jaw jaw);

struct ArchLayout {
  Jaw jaw = Jaw::Maxillary;
  ArchParameters parameters;
  std::vector<ToothModel> teeth;  // quadrant 1 or 4 first (11..17 / 41..47), then 2 or 3
};

// The variation's missing teeth leave their place empty (the others stand where they
// would with every tooth present); its overlaps, rotations and sizes shape the rest.
ArchLayout layArch(Jaw jaw, uint64_t seed, const CastVariation& variation = {});

// Placement of one quadrant on the side x > 0 (side = +1) or x < 0 (side = -1): the
// central incisor reaches mesialOverlap/2 past the midline, each next tooth is pushed
// distally along the curve until it overlaps its mesial neighbour by its mesialOverlap
// (a negative overlap leaves a gap), both footprints turned by their rotations.
std::vector<ToothPlacement> placeQuadrant(const Parabola& curve, const std::vector<ToothSpec>& specs, double side);

}  // namespace divitor::phantom
