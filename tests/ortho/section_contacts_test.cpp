// Contacts between two arches' section polylines in one cut plane: known circles and chains.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/ortho/section_contacts.h"

namespace divitor::ortho {
namespace {

SectionLoop circle(Vec3 centre, double r, int n, double phase = 0) {
  SectionLoop l;
  for (int i = 0; i < n; ++i) {
    const double t = phase + 2 * std::numbers::pi * i / n;
    l.points.push_back(centre + Vec3{r * std::cos(t), 0, r * std::sin(t)});
  }
  l.closed = true;
  return l;
}

TEST(SectionContacts, TwoCirclesAFractionApartTouchOnceAtTheirClosestPoints) {
  // Upper circle above the lower one in the plane y = 0, 0.2 mm apart at x = 0.
  const auto upper = circle({0, 0, 10.1}, 10, 720, -std::numbers::pi / 2);
  const auto lower = circle({0, 0, -10.1}, 10, 720);
  const auto c = findSectionContacts({upper}, {lower}, 0.3);
  ASSERT_EQ(c.contacts.size(), 1u);
  EXPECT_NEAR(c.contacts[0].distance, 0.2, 1e-3);
  EXPECT_NEAR(c.contacts[0].maxillaryPoint.x, 0, 1e-6);
  EXPECT_NEAR(c.contacts[0].maxillaryPoint.z, 0.1, 1e-6);
  EXPECT_NEAR(c.contacts[0].mandiblePoint.z, -0.1, 1e-3);
  // Within 0.3 mm: 2·(10.1 − 10·cos θ) ≤ 0.3 ⇒ |θ| ≤ acos(0.995), an arc of 2·10·θ.
  const double arc = 2 * 10 * std::acos(0.995);
  EXPECT_NEAR(c.contacts[0].length, arc, 2 * 2 * std::numbers::pi * 10 / 720);
  EXPECT_NEAR(c.closest.distance, 0.2, 1e-3);
}

TEST(SectionContacts, NoContactStillReportsTheClosestApproach) {
  const auto upper = circle({0, 0, 11}, 10, 360);
  const auto lower = circle({0, 0, -11}, 10, 360);
  const auto c = findSectionContacts({upper}, {lower}, 0.3);
  EXPECT_TRUE(c.contacts.empty());
  EXPECT_NEAR(c.closest.distance, 2.0, 1e-3);
  EXPECT_NEAR(c.closest.maxillaryPoint.z, 1.0, 1e-3);
}

TEST(SectionContacts, ARunThatWrapsRoundTheFirstPointIsOneContact) {
  // The loop starts in the middle of the contact zone (phase −π/2 puts point 0 at the bottom).
  const auto upper = circle({0, 0, 10.05}, 10, 720, -std::numbers::pi / 2);
  const auto lower = circle({0, 0, -10.05}, 10, 720);
  EXPECT_EQ(findSectionContacts({upper}, {lower}, 0.3).contacts.size(), 1u);
  // And a loop whose start is far from it gives the same single contact.
  const auto shifted = circle({0, 0, 10.05}, 10, 720, 1.0);
  EXPECT_EQ(findSectionContacts({shifted}, {lower}, 0.3).contacts.size(), 1u);
}

TEST(SectionContacts, OpenChainsAndSeveralContacts) {
  // A lower chain with two bumps under a flat upper chain: two contacts.
  SectionLoop upper, lower;
  upper.closed = lower.closed = false;
  for (int i = 0; i <= 200; ++i) {
    const double x = -10 + 0.1 * i;
    upper.points.push_back({x, 0, 1});
    const double bump = std::max(0.0, 1 - std::abs(std::abs(x) - 5));  // peaks at x = ±5
    lower.points.push_back({x, 0, bump * 0.95});
  }
  const auto c = findSectionContacts({upper}, {lower}, 0.1);
  ASSERT_EQ(c.contacts.size(), 2u);
  EXPECT_NEAR(std::abs(c.contacts[0].maxillaryPoint.x), 5, 0.1);
  EXPECT_NEAR(std::abs(c.contacts[1].maxillaryPoint.x), 5, 0.1);
  EXPECT_NEAR(c.closest.distance, 0.05, 0.01);
}

TEST(SectionContacts, EmptySideHasNoContactAndAnInfiniteClosestDistance) {
  const auto c = findSectionContacts({circle({0, 0, 0}, 1, 10)}, {}, 0.3);
  EXPECT_TRUE(c.contacts.empty());
  EXPECT_TRUE(std::isinf(c.closest.distance));
}

}  // namespace
}  // namespace divitor::ortho
