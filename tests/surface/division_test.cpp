// Division chords pass between the children: the shortest separating chord near the
// children's closest points may run through the big child (a tooth chain merging into the
// base beside a needle mark), which would band part of it to the wrong child.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/contour/contour.h"
#include "core/contour/polygon_overlap.h"
#include "core/surface/complex_division.h"
#include "core/surface/simple_division.h"
#include "tests/surface/shape_stacks.h"

namespace divitor::surface {
namespace {

std::vector<Vec2> rectangle(double x0, double y0, double x1, double y1, double step) {
  return testshapes::polygonThrough({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, step);
}

std::vector<Vec2> circle(Vec2 c, double r, int n) {
  std::vector<Vec2> out;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * 3.14159265358979 * k / n;
    out.push_back(c + Vec2{r * std::cos(a), r * std::sin(a)});
  }
  return out;
}

// Each part holds all of its child's area.
void expectChildrenWhole(const Division& d, const std::vector<std::vector<Vec2>>& children) {
  ASSERT_EQ(d.parts.size(), children.size());
  for (size_t k = 0; k < d.parts.size(); ++k) {
    const std::vector<Vec2> part = pointsOf(d.parts[k], d.points);
    const auto& child = children[static_cast<size_t>(d.childOfPart[k])];
    const double inside = contour::overlapArea(part, child, 0.05);
    EXPECT_NEAR(inside, std::abs(contour::orientedArea(child)), 0.02 * std::abs(contour::orientedArea(child))) << "part " << k;
  }
}

TEST(Division, ChordPassesBetweenABigChildAndASmallOne) {
  // Base 40 mm long, 10 mm wide at the left widening to 12 at the right; a chain 2..30
  // and a needle at x 33.5: the shortest chords across the base within the region of
  // interest lie over the chain's end and cut it.
  const auto father = testshapes::polygonThrough({{0, 0}, {40, 0}, {40, 12}, {0, 10}}, 1.0);
  const std::vector<std::vector<Vec2>> children{rectangle(2, 2, 30, 8, 0.5), circle({33.5, 5}, 0.6, 12)};
  DivisionOptions o;
  o.chordSpacing = o.lineSpacing = 0.25;
  const auto d = simpleDivision(father, {}, {{&children[0]}, {&children[1]}}, o);
  ASSERT_TRUE(d.has_value());
  expectChildrenWhole(*d, children);
}

TEST(Division, NecksOfATouchingChainCutBetweenItsTeeth) {
  // Five discs touching in a row (the father) over three children: the first two teeth
  // still joined, then the third alone, then the last two joined. The narrowest necks are
  // all alike; only those between the children leave each child whole.
  std::vector<Vec2> father;
  {
    // The union of five discs of radius 3 at x = 0, 5.6, ..., as a polar-free outline:
    // walk the upper arcs left to right, the lower arcs right to left.
    const double r = 3, step = 5.6;
    for (int t = 0; t < 5; ++t)
      for (int k = 0; k <= 20; ++k) {
        const double a = 3.14159265358979 * (1 - k / 20.0);
        const Vec2 p{t * step + r * std::cos(a), r * std::sin(a)};
        if ((t > 0 && p.x < t * step - step / 2) || (t < 4 && p.x > t * step + step / 2)) continue;
        father.push_back(p);
      }
    for (int t = 4; t >= 0; --t)
      for (int k = 0; k <= 20; ++k) {
        const double a = 3.14159265358979 * (k / 20.0);
        const Vec2 p{t * step + r * std::cos(a), -r * std::sin(a)};
        if ((t > 0 && p.x < t * step - step / 2) || (t < 4 && p.x > t * step + step / 2)) continue;
        father.push_back(p);
      }
  }
  std::reverse(father.begin(), father.end());  // the walk above runs clockwise
  ASSERT_GT(contour::orientedArea(father), 0);
  auto capsule = [](double xa, double xb, double r) {
    std::vector<Vec2> out;
    for (int k = 0; k <= 16; ++k) {
      const double a = -3.14159265358979 / 2 + 3.14159265358979 * k / 16;
      out.push_back({xb + r * std::cos(a), r * std::sin(a)});
    }
    for (int k = 0; k <= 16; ++k) {
      const double a = 3.14159265358979 / 2 + 3.14159265358979 * k / 16;
      out.push_back({xa + r * std::cos(a), r * std::sin(a)});
    }
    return out;
  };
  // Capsules thinner than the necks (half-height 1.08), so each child lies inside the father.
  const std::vector<std::vector<Vec2>> children{capsule(0, 5.6, 1.0), circle({11.2, 0}, 2.2, 24), capsule(16.8, 22.4, 1.0)};
  DivisionOptions o;
  o.chordSpacing = o.lineSpacing = 0.25;
  const auto d = complexDivision(father, {}, {{&children[0]}, {&children[1]}, {&children[2]}}, o);
  ASSERT_TRUE(d.has_value());
  expectChildrenWhole(*d, children);
}

}  // namespace
}  // namespace divitor::surface

namespace divitor::surface {
namespace {

// The budget bounds the search: with no chord allowed to be weighed the division that
// succeeds above gives up (and the slab takes the fallback) instead of searching on.
// A chord that leaves its end almost along the boundary would give the part on that side a
// needle, whose band folds: a merge of the 6°-tilted phantom had one 1° off its edge.
TEST(Division, AChordGrazingTheBoundaryAtAnEndIsNotInside) {
  const std::vector<Vec2> loop = rectangle(0, 0, 20, 4, 1);
  auto at = [&](Vec2 p) {
    return static_cast<int>(std::find_if(loop.begin(), loop.end(), [&](Vec2 v) { return norm(v - p) < 1e-9; }) - loop.begin());
  };
  EXPECT_FALSE(chordInside(loop, at({0, 0}), at({20, 1}), {}));  // 2.9° off the bottom edge
  EXPECT_TRUE(chordInside(loop, at({0, 0}), at({20, 2}), {}));   // 5.7°
  EXPECT_TRUE(chordInside(loop, at({0, 0}), at({20, 4}), {}));   // 11.3°: a diagonal
  EXPECT_TRUE(chordInside(loop, at({3, 0}), at({3, 4}), {}));    // across
}

TEST(Division, GivesUpWhenItsChordBudgetIsSpent) {
  const auto father = testshapes::polygonThrough({{0, 0}, {40, 0}, {40, 12}, {0, 10}}, 1.0);
  const std::vector<std::vector<Vec2>> children{rectangle(2, 2, 30, 8, 0.5), circle({33.5, 5}, 0.6, 12)};
  DivisionOptions o;
  o.chordSpacing = o.lineSpacing = 0.25;
  o.strictCutTries = 0;
  o.lastCutTries = 0;
  EXPECT_FALSE(simpleDivision(father, {}, {{&children[0]}, {&children[1]}}, o).has_value());
  EXPECT_FALSE(complexDivision(father, {}, {{&children[0]}, {&children[1]}}, o).has_value());
  o.strictCutTries = DivisionOptions{}.strictCutTries;  // the default budget finds it
  o.lastCutTries = DivisionOptions{}.lastCutTries;
  const auto d = simpleDivision(father, {}, {{&children[0]}, {&children[1]}}, o);
  ASSERT_TRUE(d.has_value());
  expectChildrenWhole(*d, children);
}

}  // namespace
}  // namespace divitor::surface
