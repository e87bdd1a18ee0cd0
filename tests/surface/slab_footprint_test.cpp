// The slab footprint: where exactly one of two layers is material, widened by a cell round
// the contours; a triangle over both layers' material or over both layers' air leaves it.
#include "core/surface/slab_footprint.h"

#include <gtest/gtest.h>

#include "tests/surface/shape_stacks.h"

namespace divitor::surface {
namespace {

using testshapes::disc;
using testshapes::layerOf;

TEST(SlabFootprint, HoldsTheRingOfAStepAndNotTheMaterialOrTheAirBesideIt) {
  const contour::Layer lower = layerOf([](Vec2 p) { return disc(p, {0, 0}, 10); }, 0);
  const contour::Layer upper = layerOf([](Vec2 p) { return disc(p, {0, 0}, 5); }, 1);
  const SlabFootprint f(lower, upper, 0.25);
  EXPECT_TRUE(f.covers({6, 0}, {9, 0}, {7.5, 1}));      // on the step's ring (lower only)
  EXPECT_TRUE(f.covers({4.9, 0}, {6, 0.2}, {5.5, -0.3}));  // across the upper contour, within a cell
  EXPECT_FALSE(f.covers({-2, 0}, {2, 0}, {0, 2}));      // inside both: through the material
  EXPECT_FALSE(f.covers({11, 0}, {14, 0}, {12, 2}));    // beside both: in the air
  EXPECT_FALSE(f.covers({6, 0}, {9, 0}, {0, 0}));       // from the ring into the material
}

TEST(SlabFootprint, AGapBetweenTwoSlabsUnderABridgeIsInItsFootprint) {
  // Two bars 2 mm apart below, one bridge across both above: the gap is air below and
  // material above (the bridge's underside lies there); a triangle over a bar is not.
  auto bar = [](Vec2 p, double y0) { return std::min(4 - std::abs(p.y - y0), 10 - std::abs(p.x)); };
  const contour::Layer lower = layerOf([&](Vec2 p) { return std::max(bar(p, -5), bar(p, 5)); }, 0);
  const contour::Layer upper = layerOf([](Vec2 p) { return std::min(9 - std::abs(p.y), 10 - std::abs(p.x)); }, 1);
  const SlabFootprint f(lower, upper, 0.25);
  EXPECT_TRUE(f.covers({-5, 0}, {5, 0}, {0, 0.5}));
  EXPECT_FALSE(f.covers({-5, 5}, {5, 5}, {0, 6}));
  // Below a gap with air above too (two bars on two bars), the gap is outside.
  const SlabFootprint g(lower, lower, 0.25);
  EXPECT_FALSE(g.covers({-5, 0}, {5, 0}, {0, 0.5}));
  EXPECT_TRUE(g.covers({-5, 1}, {5, 1}, {0, 1.1}));  // along the bars' edge, within a cell
}

}  // namespace
}  // namespace divitor::surface
