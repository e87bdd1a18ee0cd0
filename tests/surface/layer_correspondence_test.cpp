// Layer correspondence by true overlap: every kind of event on hand-made layers, holes to
// holes, and the horseshoe case where bounding boxes overlap but the regions do not.
#include "core/surface/layer_correspondence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace divitor::surface {

namespace {

using contour::Layer;

std::vector<Vec2> square(double x, double y, double side, bool clockwise = false) {
  std::vector<Vec2> s{{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}};
  if (clockwise) std::reverse(s.begin(), s.end());
  return s;
}

Layer layer(std::vector<std::vector<Vec2>> loops, double z) { return contour::layerFromLoops(std::move(loops), z); }

std::vector<LayerEvent> events(const Layer& lower, const Layer& upper) {
  return classifyEvents(lower, upper, contourOverlaps(lower, upper, 0.05));
}

int count(const std::vector<LayerEvent>& es, EventKind kind) {
  return static_cast<int>(std::count_if(es.begin(), es.end(), [&](const LayerEvent& e) { return e.kind == kind; }));
}

}  // namespace

TEST(LayerCorrespondence, OverlapAreaIsTheSharedRegion) {
  const Layer lower = layer({square(0, 0, 10)}, 0), upper = layer({square(4, 5, 10)}, 1);
  const auto overlaps = contourOverlaps(lower, upper, 0.01);
  ASSERT_EQ(overlaps.size(), 1u);
  EXPECT_EQ(overlaps[0].lower, 0);
  EXPECT_EQ(overlaps[0].upper, 0);
  EXPECT_NEAR(overlaps[0].area, 6.0 * 5.0, 0.1);  // [4,10] x [5,10]
  const auto es = events(lower, upper);
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].kind, EventKind::OneToOne);
}

// Two blocks side by side whose boxes interleave (a horseshoe's arms): only regions count.
TEST(LayerCorrespondence, BoundingBoxesOverlappingIsNotOverlap) {
  // An L-shaped outline below, a square in its notch above: boxes overlap, regions do not.
  const std::vector<Vec2> ell{{0, 0}, {10, 0}, {10, 4}, {4, 4}, {4, 10}, {0, 10}};
  const Layer lower = layer({ell}, 0), upper = layer({square(5, 5, 4)}, 1);
  EXPECT_TRUE(contourOverlaps(lower, upper, 0.05).empty());
  const auto es = events(lower, upper);
  EXPECT_EQ(count(es, EventKind::Death), 1);
  EXPECT_EQ(count(es, EventKind::Birth), 1);
}

TEST(LayerCorrespondence, DivisionsMergesBirthsAndDeaths) {
  const auto wide = square(0, 0, 30);
  // 1 → 2 and 2 → 1
  {
    const Layer one = layer({square(0, 0, 30)}, 0), two = layer({square(1, 1, 10), square(18, 1, 10)}, 1);
    auto es = events(one, two);
    ASSERT_EQ(es.size(), 1u);
    EXPECT_EQ(es[0].kind, EventKind::SimpleDivision);
    EXPECT_EQ(es[0].upper.size(), 2u);
    es = events(two, one);
    ASSERT_EQ(es.size(), 1u);
    EXPECT_EQ(es[0].kind, EventKind::SimpleMerge);
  }
  // 1 → 3 and 3 → 1
  {
    const Layer one = layer({wide}, 0), three = layer({square(1, 1, 8), square(11, 1, 8), square(21, 1, 8)}, 1);
    EXPECT_EQ(events(one, three)[0].kind, EventKind::ComplexDivision);
    EXPECT_EQ(events(three, one)[0].kind, EventKind::ComplexMerge);
  }
  // 2 → 2 chained through overlaps: many to many.
  {
    const Layer lower = layer({square(0, 0, 10), square(12, 0, 10)}, 0);
    const Layer upper = layer({square(5, 0, 10), square(17, 0, 10)}, 1);  // the first touches both below
    const auto es = events(lower, upper);
    ASSERT_EQ(es.size(), 1u);
    EXPECT_EQ(es[0].kind, EventKind::ManyToMany);
  }
  // A contour with nothing above dies; one with nothing below is born.
  {
    const Layer lower = layer({square(0, 0, 5), square(50, 50, 5)}, 0), upper = layer({square(0, 0, 5), square(90, 0, 5)}, 1);
    const auto es = events(lower, upper);
    EXPECT_EQ(count(es, EventKind::OneToOne), 1);
    EXPECT_EQ(count(es, EventKind::Death), 1);
    EXPECT_EQ(count(es, EventKind::Birth), 1);
    for (const auto& e : es) {
      if (e.kind == EventKind::Death) {
        EXPECT_EQ(e.lower, std::vector<int>{1});
      }
      if (e.kind == EventKind::Birth) {
        EXPECT_EQ(e.upper, std::vector<int>{1});
      }
    }
  }
}

// Holes correspond to holes and outer boundaries to outer ones, even where a hole of one
// layer lies over the material of the other.
TEST(LayerCorrespondence, HolesCorrespondToHolesOnly) {
  const Layer lower = layer({square(0, 0, 20), square(5, 5, 10, true)}, 0);
  const Layer upper = layer({square(0, 0, 20), square(6, 6, 10, true)}, 1);
  ASSERT_TRUE(lower.contours[1].hole);
  ASSERT_TRUE(upper.contours[1].hole);
  const auto overlaps = contourOverlaps(lower, upper, 0.05);
  for (const Overlap& o : overlaps) EXPECT_EQ(lower.contours[o.lower].hole, upper.contours[o.upper].hole);
  const auto es = events(lower, upper);
  EXPECT_EQ(count(es, EventKind::OneToOne), 2);
  // The outer region is the ring (the hole is not material): the outers share the ring's overlap.
  for (const Overlap& o : overlaps)
    if (!lower.contours[o.lower].hole) {
      EXPECT_NEAR(o.area, 400.0 - 100.0 - 100.0 + 81.0, 1.0);
    }
  // A hole that closes above: its outer goes on one to one, the hole dies.
  const Layer solid = layer({square(0, 0, 20)}, 2);
  const auto closing = events(upper, solid);
  EXPECT_EQ(count(closing, EventKind::OneToOne), 1);
  EXPECT_EQ(count(closing, EventKind::Death), 1);
}

TEST(LayerCorrespondence, EventNamesAreDistinct) {
  std::set<std::string> names;
  for (EventKind k : {EventKind::OneToOne, EventKind::SimpleDivision, EventKind::ComplexDivision, EventKind::SimpleMerge,
                      EventKind::ComplexMerge, EventKind::ManyToMany, EventKind::Birth, EventKind::Death})
    names.insert(eventName(k));
  EXPECT_EQ(names.size(), 8u);
}

}  // namespace divitor::surface
