// Cutting a quadrant's thickness profile into numbered teeth (core/ortho/quadrant_numbering.h):
// contacts, a missing tooth's space, a shallow neck between crowded teeth, and a false
// neck inside one crown.
#include <gtest/gtest.h>

#include <vector>

#include "core/ortho/quadrant_numbering.h"

namespace divitor::ortho {
namespace {

// Teeth of the given widths standing side by side from the midline; a width of 0 is a
// missing tooth (its typical width left as space). Each contact is a neck of `neck` ratio.
std::vector<ProfileRun> quadrant(batch::Arch jaw, const std::vector<double>& widths, double neck) {
  std::vector<ProfileRun> runs;
  double at = 0;
  bool open = false;
  for (size_t p = 0; p < widths.size(); ++p) {
    const double w = widths[p] > 0 ? widths[p] : typicalMesiodistalMm(jaw, static_cast<int>(p) + 1);
    if (widths[p] <= 0) {
      open = false;
      at += w;
      continue;
    }
    if (!open) runs.push_back({at, at, {}, {}});
    else runs.back().necks.push_back({at, neck});
    at += w;
    runs.back().farMm = at;
    open = true;
  }
  return runs;
}

std::vector<int> positions(const QuadrantNumbering& n) {
  std::vector<int> out;
  for (const QuadrantTooth& t : n.teeth) out.push_back(t.position);
  return out;
}

TEST(QuadrantNumbering, AFullQuadrantIsNumberedFromTheMidline) {
  for (batch::Arch jaw : {batch::Arch::Maxillary, batch::Arch::Mandible}) {
    std::vector<double> w;
    for (int p = 1; p <= 7; ++p) w.push_back(typicalMesiodistalMm(jaw, p));
    const QuadrantNumbering n = numberQuadrant(quadrant(jaw, w, 0.3), jaw);
    EXPECT_EQ(positions(n), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  }
}

TEST(QuadrantNumbering, AMissingToothsSpaceIsNotGivenToItsNeighbour) {
  // Upper second premolar missing, its space open: the first molar stays 6.
  const std::vector<double> w{8.5, 6.6, 7.7, 7.1, 0, 10.1, 9.2};
  const QuadrantNumbering n = numberQuadrant(quadrant(batch::Arch::Maxillary, w, 0.3), batch::Arch::Maxillary);
  EXPECT_EQ(positions(n), (std::vector<int>{1, 2, 3, 4, 6, 7}));
  // A missing lateral incisor on the mandible, and its second molar.
  const std::vector<double> m{5.3, 0, 6.8, 7.0, 7.2, 11.0, 0};
  EXPECT_EQ(positions(numberQuadrant(quadrant(batch::Arch::Mandible, m, 0.3), batch::Arch::Mandible)),
            (std::vector<int>{1, 3, 4, 5, 6}));
}

TEST(QuadrantNumbering, CrowdedTeethWithAShallowNeckAreStillTwo) {
  // 1.2 mm overlap: the profile dips only to 0.75 of its peaks between canine and premolar.
  std::vector<ProfileRun> runs = quadrant(batch::Arch::Maxillary, {8.5, 6.6, 7.0, 6.4, 6.8, 10.1, 9.2}, 0.3);
  runs[0].necks[2].ratio = 0.75;
  EXPECT_EQ(positions(numberQuadrant(runs, batch::Arch::Maxillary)), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
}

TEST(QuadrantNumbering, AShallowDipInsideOneCrownIsNoNeck) {
  // A first molar with a dip at its middle (between its cusps).
  std::vector<ProfileRun> runs = quadrant(batch::Arch::Maxillary, {8.5, 6.6, 7.7, 7.1, 6.8, 10.1, 9.2}, 0.3);
  const double molarMiddle = 8.5 + 6.6 + 7.7 + 7.1 + 6.8 + 5.05;
  auto& necks = runs[0].necks;
  necks.insert(necks.begin() + 5, ProfileNeck{molarMiddle, 0.8});
  const QuadrantNumbering n = numberQuadrant(runs, batch::Arch::Maxillary);
  EXPECT_EQ(positions(n), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_NEAR(n.teeth[5].farMm - n.teeth[5].nearMm, 10.1, 1e-9);
}

// One dentition's teeth are large together (the real crowns of case0 are 5-15 % above the
// tables): at its own size scale the quadrant fits better and is numbered right.
TEST(QuadrantNumbering, ALargeDentitionFitsBestAtItsOwnScale) {
  for (batch::Arch jaw : {batch::Arch::Maxillary, batch::Arch::Mandible}) {
    std::vector<double> w;
    for (int p = 1; p <= 7; ++p) w.push_back(1.12 * typicalMesiodistalMm(jaw, p));
    std::vector<ProfileRun> runs = quadrant(jaw, w, 0.3);
    double at = 0;
    for (int p = 1; p <= 7; ++p) {  // each tooth's width across, 12 % above the table too
      runs[0].across.push_back({at + 0.5 * w[static_cast<size_t>(p - 1)], 1.12 * typicalVestibulolingualMm(jaw, p)});
      at += w[static_cast<size_t>(p - 1)];
    }
    QuadrantNumberingOptions scaled;
    scaled.sizeScale = 1.12;
    const QuadrantNumbering own = numberQuadrant(runs, jaw, scaled), table = numberQuadrant(runs, jaw);
    EXPECT_EQ(positions(own), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
    EXPECT_LT(own.cost + 1.0, table.cost) << "necks alone cost " << own.cost;
  }
}

TEST(QuadrantNumbering, MoreThanEightTeethCannotBeNumbered) {
  std::vector<double> w(9, 5.0);
  const QuadrantNumbering n = numberQuadrant(quadrant(batch::Arch::Mandible, w, 0.1), batch::Arch::Mandible);
  // Nine deep necks: cutting every one would need nine positions; the cut left out costs.
  EXPECT_LE(n.teeth.size(), 8u);
  EXPECT_TRUE(numberQuadrant({}, batch::Arch::Mandible).teeth.empty());
}

}  // namespace
}  // namespace divitor::ortho
