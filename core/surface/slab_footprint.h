#pragma once
// Where a slab's surface may lie, seen along z. Between two consecutive layers the surface
// separates the material below from the material above, so over a point where both layers
// are material (inside the cast) or both are air (a gap, beside a step) it has nothing to
// do: its footprint is the symmetric difference of the two layers' regions, widened by
// about a cell around every contour of either layer (the contours' own noise, a wall's
// slope within the slab). A band triangle that leaves the footprint tiles across a gap or
// through the material; the slab builder tiles such a band another way. (Caps are flat faces
// of a region that is material on one layer only: inside it by construction.)
#include <cstdint>
#include <vector>

#include "core/contour/contour.h"

namespace divitor::surface {

class SlabFootprint {
 public:
  // Rasterises both layers (parity of all their contours, so holes count) at `cell`.
  // @pre cell > 0; the layers' contours closed.
  SlabFootprint(const contour::Layer& lower, const contour::Layer& upper, double cell);

  // Every point of the triangle (a, b, c), projected, lies in the footprint: sampled at
  // half a cell, each sample's cell allowed.
  bool covers(Vec2 a, Vec2 b, Vec2 c) const;

 private:
  bool allowed(Vec2 p) const;
  void fill(const contour::Layer& layer, uint8_t bit);
  void markContours(const contour::Layer& layer);

  double cell_;
  Vec2 origin_{};
  int w_ = 0, h_ = 0;
  std::vector<uint8_t> cells_;  // bit 1: lower material, bit 2: upper material, bit 4: near a contour
};

}  // namespace divitor::surface
