#pragma once
// The surface of a contour stack: for each pair of consecutive layers, the contours are
// put in correspondence by overlap and every event is triangulated — one-to-one by the
// adaptive band, divisions and merges by cutting the father (simple or complex
// division) and banding each part to its child, births and deaths by caps. A branching
// the method cannot resolve (M → N, or no separating cut) falls back, for that slab
// only, to an intermediate contour from the union of the regions of both layers at
// mid-height, which turns it into an N → 1 merge below and a 1 → M division above;
// how often that happens is counted. No band may leave its slab's footprint (where exactly
// one of the two layers is material, slab_footprint.h): one that does is tiled again, or
// its event built another way, and what cannot be is counted.
#include <cstddef>
#include <string>
#include <vector>

#include "core/contour/contour.h"
#include "core/mesh/mesh.h"
#include "core/surface/face_offset.h"
#include "core/surface/simple_division.h"

namespace divitor::surface {

struct StackSurfaceOptions {
  DivisionOptions division;
  int threads = 0;  // 0 = hardware concurrency; slabs are independent
  // A loop whose area exceeds stepRatio × its partner's and holds it strictly inside is
  // joined by vertical walls and a flat ring at mid-height instead of a ruled band; 0 = never.
  double stepRatio = 2.0;
  bool forceFallback = false;  // fault flag for tests: send every branching to the fallback
  // Where the flat faces lie between layers (face_offset.h). Given, caps are lifted off
  // their layer by a vertical wall to that height, step rings placed there, and a father
  // whose parts all step onto it is raised to it; empty: caps on the layers, rings at
  // mid-height or on the father's layer.
  FaceOffset faceOffset;
};

struct StackSurfaceStats {
  size_t layers = 0, contours = 0;
  size_t oneToOne = 0, simpleDivisions = 0, complexDivisions = 0, simpleMerges = 0, complexMerges = 0;
  size_t manyToMany = 0, births = 0, deaths = 0;
  size_t fallbacks = 0;       // events resolved by the intermediate-contour fallback
  size_t unresolved = 0;      // events even the fallback could not resolve: capped on both sides
  size_t capFailures = 0;     // caps the triangulation refused (the mesh is then open there)
  size_t domeCaps = 0;        // caps rising to a summit (a cusp's tip) instead of flat
  size_t retiledBands = 0;    // adaptive bands that folded, tiled again (band_tiling.h)
  size_t untangledBands = 0;  // ... whose minimal-area band folds too, untangled (band_tiling.h untangle)
  size_t foldedBands = 0;     // ... that untangling leaves folding: kept, they self-intersect
  size_t unboundedBands = 0;  // bands that leave their slab's footprint (slab_footprint.h) however tiled: kept
  size_t boundedSteps = 0;    // one-to-one bands that left it, stepped (wall and flat ring) though under stepRatio
  std::vector<std::string> notes;  // one line per fallback / unresolved event: where and what
  StackSurfaceStats& operator+=(const StackSurfaceStats& o);
  std::string summary() const;
};

struct StackSurface {
  Mesh mesh;  // in the container's frame: (x, y) of the contours, z of the layers
  StackSurfaceStats stats;
};

// @pre layers sorted by increasing z; contours closed, oriented (outer CCW, holes CW),
//      at least 3 points, no two consecutive points equal, with a valid parent hierarchy.
StackSurface surfaceFromContours(const contour::Container& container, const StackSurfaceOptions& options = {});

}  // namespace divitor::surface
