// The tooth grid model: validation against the volume (clear errors naming the key image
// and the cell) and the prediction of the cells for every slice.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/error/error.h"
#include "core/ortho/tooth_grid.h"
#include "core/ortho/tooth_segmentation.h"

namespace divitor::ortho {
namespace {

using batch::Arch;
using batch::KeyImage;
using batch::ToothCell;

Volume airVolume(int columns, int rows, int slices) {
  Volume v;
  v.size = {columns, rows, slices};
  v.spacing = {0.4, 0.4, 0.4};
  v.hu.assign(v.voxelCount(), -1000);
  return v;
}

// The BadInput message of validateToothGrid, or "" when it passes.
std::string gridError(const std::vector<KeyImage>& grid, Arch jaw = Arch::Maxillary) {
  const Volume v = airVolume(64, 48, 20);
  try {
    validateToothGrid(grid, v, jaw);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

TEST(ToothGridValidation, AcceptsAGoodGrid) {
  EXPECT_EQ(gridError({{Arch::Maxillary, 10, {{11, 30, 5, 8, 8}, {21, 20, 5, 8, 8}, {18, 0, 0, 64, 48}}},
                       {Arch::Maxillary, 12, {{11, 31, 5, 8, 8}}}}),
            "");
  EXPECT_EQ(gridError({{Arch::Mandible, 0, {{31, 30, 5, 8, 8}, {48, 2, 2, 3, 3}, {75, 1, 1, 1, 1}}}}, Arch::Mandible),
            "");
}

TEST(ToothGridValidation, NumberTwiceOnOneKeyImage) {
  EXPECT_EQ(gridError({{Arch::Maxillary, 10, {{11, 30, 5, 8, 8}, {11, 20, 5, 8, 8}}}}),
            "<tooth-grid><key-image role=maxillary slice=10><cell fdi=11>: tooth given twice in one key image");
}

TEST(ToothGridValidation, CellOutsideTheImage) {
  const std::string e = gridError({{Arch::Maxillary, 10, {{11, 60, 5, 8, 8}}}});
  EXPECT_EQ(e.rfind("<tooth-grid><key-image role=maxillary slice=10><cell fdi=11>: cell (column 60", 0), 0u) << e;
  EXPECT_NE(e.find("lies outside the 64 x 48 image"), std::string::npos) << e;
  EXPECT_NE(gridError({{Arch::Maxillary, 10, {{12, 0, 45, 8, 4}}}}).find("<cell fdi=12>: cell"), std::string::npos);
  EXPECT_NE(gridError({{Arch::Maxillary, 10, {{12, -1, 0, 8, 4}}}}).find("outside"), std::string::npos);
  EXPECT_NE(gridError({{Arch::Maxillary, 10, {{12, 1, 0, 0, 4}}}}).find("width and height > 0"), std::string::npos);
}

TEST(ToothGridValidation, WrongJaw) {
  EXPECT_EQ(gridError({{Arch::Maxillary, 3, {{11, 1, 1, 5, 5}, {31, 10, 1, 5, 5}}}}),
            "<tooth-grid><key-image role=maxillary slice=3><cell fdi=31>: not an FDI tooth number of the maxillary jaw");
  EXPECT_NE(gridError({{Arch::Mandible, 3, {{19, 1, 1, 5, 5}}}}, Arch::Mandible).find("fdi=19>: not an FDI"),
            std::string::npos);
  EXPECT_NE(gridError({{Arch::Maxillary, 3, {{56, 1, 1, 5, 5}}}}).find("fdi=56>: not an FDI"), std::string::npos);
  EXPECT_NE(gridError({{Arch::Both, 3, {{11, 1, 1, 5, 5}}}}).find("role must be maxillary or mandible"),
            std::string::npos);
}

TEST(ToothGridValidation, SliceOutOfRange) {
  EXPECT_EQ(gridError({{Arch::Maxillary, 20, {{11, 1, 1, 5, 5}}}}),
            "<tooth-grid><key-image role=maxillary slice=20>: slice out of range: the series has 20 slices (0..19)");
  EXPECT_NE(gridError({{Arch::Maxillary, -1, {{11, 1, 1, 5, 5}}}}).find("slice=-1>: slice out of range"),
            std::string::npos);
}

TEST(ToothGridValidation, TwoKeyImagesOnOneSliceAndEmptyKeyImage) {
  EXPECT_NE(gridError({{Arch::Maxillary, 4, {{11, 1, 1, 5, 5}}}, {Arch::Maxillary, 4, {{12, 1, 1, 5, 5}}}})
                .find("slice=4>: two key images on one slice"),
            std::string::npos);
  EXPECT_NE(gridError({{Arch::Maxillary, 4, {}}}).find("slice=4>: no <cell>"), std::string::npos);
}

TEST(ToothGridValidation, OtherJawsKeyImagesAreIgnored) {
  // A batch file's grid holds both arches: the mandible's key images do not concern the maxillary.
  EXPECT_EQ(gridError({{Arch::Mandible, 99, {{31, 100, 1, 5, 5}}}}, Arch::Maxillary), "");
  EXPECT_EQ(keyImagesOf({{Arch::Mandible, 9, {{31, 1, 1, 5, 5}}}, {Arch::Maxillary, 7, {{11, 1, 1, 5, 5}}},
                         {Arch::Maxillary, 2, {{11, 1, 1, 5, 5}}}},
                        Arch::Maxillary)
                .size(),
            2u);
}

TEST(ToothGridValidation, SegmentTeethReportsTheBadGrid) {
  const Volume v = airVolume(64, 48, 20);
  try {
    segmentTeeth(v, Arch::Maxillary, {{Arch::Maxillary, 10, {{11, 30, 5, 8, 8}, {11, 20, 5, 8, 8}}}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "<tooth-grid><key-image role=maxillary slice=10><cell fdi=11>: tooth given twice in one key image");
  }
  EXPECT_THROW(segmentTeeth(v, Arch::Both, {}), Error);
}

// Volumes the teeth cannot come from: clear BadInput, never a crash.
TEST(ToothGridErrors, VolumesWithoutCrowns) {
  auto message = [](const Volume& v) -> std::string {
    try {
      segmentTeeth(v, Arch::Maxillary, {});
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(airVolume(32, 32, 2)).find("at least 3 slices"), std::string::npos);
  Volume empty = airVolume(32, 32, 8);
  empty.hu.pop_back();
  EXPECT_NE(message(empty).find("at least 3 slices"), std::string::npos);
  // One grey value: no plaster to threshold.
  EXPECT_FALSE(message(airVolume(32, 32, 8)).empty());
  // A slab of plaster and nothing beyond it: no crowns.
  Volume slab = airVolume(32, 32, 8);
  for (int k = 2; k < 6; ++k)
    for (int j = 4; j < 28; ++j)
      for (int i = 4; i < 28; ++i) slab.hu[slab.index(i, j, k)] = 1800;
  ortho::TeethOptions options;
  options.thresholdHu = 400;
  try {
    segmentTeeth(slab, Arch::Maxillary, {}, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no crowns"), std::string::npos) << e.what();
  }
  // Crowns that do not follow an arch: one square block on the slab.
  for (int k = 6; k < 8; ++k)
    for (int j = 12; j < 20; ++j)
      for (int i = 12; i < 20; ++i) slab.hu[slab.index(i, j, k)] = 1800;
  try {
    segmentTeeth(slab, Arch::Maxillary, {}, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(proposed)"), std::string::npos) << e.what();
  }
  options.thresholdHu = 5000;
  EXPECT_THROW(segmentTeeth(slab, Arch::Maxillary, {}, options), Error);
}

// A crown leaning out of its cell: the cell follows the plaster (re-anchoring) and the
// whole crown is kept, down to the base face where it stops.
TEST(ToothGridReanchoring, LeaningCrownIsFollowedOutOfItsCell) {
  Volume v = airVolume(64, 64, 40);
  for (int k = 0; k < 10; ++k)  // the base slab
    for (int j = 2; j < 62; ++j)
      for (int i = 2; i < 62; ++i) v.hu[v.index(i, j, k)] = 1800;
  size_t crown = 0;
  for (int k = 10; k < 36; ++k) {  // a disc of radius 7 px leaning 0.4 px a slice along i
    const double ci = 20 + 0.4 * (k - 10), cj = 30;
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i)
        if ((i - ci) * (i - ci) + (j - cj) * (j - cj) <= 49) {
          v.hu[v.index(i, j, k)] = 1800;
          ++crown;
        }
  }
  // The cell is set at the tip (slice 35, disc centre i = 30) and reaches i = 20..41: the
  // crown's foot (centre i = 20, from i = 13) lies outside it.
  const std::vector<KeyImage> grid{{Arch::Mandible, 35, {{31, 20, 20, 22, 21}}}};
  TeethOptions options;
  options.thresholdHu = 400;
  const TeethResult r = segmentTeeth(v, Arch::Mandible, grid, options);
  ASSERT_EQ(r.teeth.size(), 1u);
  ASSERT_EQ(r.summary.size(), 1u);
  EXPECT_TRUE(r.summary[0].reanchored);
  EXPECT_EQ(r.summary[0].firstSlice, 10);
  EXPECT_EQ(r.summary[0].lastSlice, 35);
  EXPECT_EQ(r.summary[0].faceSlice, 9);
  EXPECT_NEAR(static_cast<double>(r.summary[0].voxels), static_cast<double>(crown), 0.02 * static_cast<double>(crown));
  EXPECT_TRUE(r.summary[0].closed);
  // Its mesh reaches the foot of the crown, outside the key image's cell.
  double lowest = 1e9;
  for (const Vec3& p : r.teeth[0].mesh.vertices) lowest = std::min(lowest, p.x / 0.4);
  EXPECT_LT(lowest, 14.5);
}

TEST(ToothGridNumbers, FdiOfJaw) {
  for (int q : {1, 2})
    for (int p = 1; p <= 8; ++p) {
      EXPECT_TRUE(isFdiOfJaw(q * 10 + p, Arch::Maxillary));
      EXPECT_FALSE(isFdiOfJaw(q * 10 + p, Arch::Mandible));
    }
  for (int q : {3, 4})
    for (int p = 1; p <= 8; ++p) EXPECT_TRUE(isFdiOfJaw(q * 10 + p, Arch::Mandible));
  EXPECT_TRUE(isFdiOfJaw(55, Arch::Maxillary));
  EXPECT_TRUE(isFdiOfJaw(85, Arch::Mandible));
  for (int bad : {0, 10, 19, 20, 49, 56, 86, 91, 111, -11}) {
    EXPECT_FALSE(isFdiOfJaw(bad, Arch::Maxillary)) << bad;
    EXPECT_FALSE(isFdiOfJaw(bad, Arch::Mandible)) << bad;
  }
  EXPECT_EQ(permanentQuadrant(Arch::Maxillary, -1), 1);
  EXPECT_EQ(permanentQuadrant(Arch::Maxillary, 1), 2);
  EXPECT_EQ(permanentQuadrant(Arch::Mandible, 1), 3);
  EXPECT_EQ(permanentQuadrant(Arch::Mandible, -1), 4);
}

TEST(ToothGridPrediction, InterpolatesBetweenKeyImagesAndHoldsBeyondThem) {
  const std::vector<KeyImage> keys{{Arch::Maxillary, 4, {{11, 10, 20, 8, 6}, {12, 30, 30, 5, 5}}},
                                   {Arch::Maxillary, 8, {{11, 14, 18, 10, 6}}}};
  const auto grid = predictGrid(keys, 12);
  ASSERT_EQ(grid.size(), 2u);
  const auto& a = grid.at(11);
  ASSERT_EQ(a.size(), 12u);
  EXPECT_DOUBLE_EQ(a[4].column, 10);
  EXPECT_DOUBLE_EQ(a[6].column, 12);
  EXPECT_DOUBLE_EQ(a[6].row, 19);
  EXPECT_DOUBLE_EQ(a[6].width, 9);
  EXPECT_DOUBLE_EQ(a[8].column, 14);
  // Beyond the last key image and before the first: held as there.
  EXPECT_DOUBLE_EQ(a[10].width, 10);
  EXPECT_DOUBLE_EQ(a[10].column, 14);
  EXPECT_DOUBLE_EQ(a[11].row, 18);
  EXPECT_DOUBLE_EQ(a[0].width, 8);
  EXPECT_DOUBLE_EQ(a[0].column, 10);
  EXPECT_DOUBLE_EQ(a[3].row, 20);
  // A tooth on one key image only is held still.
  for (const CellRect& c : grid.at(12)) {
    EXPECT_DOUBLE_EQ(c.column, 30);
    EXPECT_DOUBLE_EQ(c.row, 30);
  }
}

TEST(ToothGridPrediction, CellCoversPixelCentresInsideIt) {
  const CellRect c{10, 20, 3, 2};
  EXPECT_TRUE(c.contains(10, 20));
  EXPECT_TRUE(c.contains(12, 21));
  EXPECT_FALSE(c.contains(13, 21));
  EXPECT_FALSE(c.contains(12, 22));
  EXPECT_FALSE(c.contains(9, 20));
}

}  // namespace
}  // namespace divitor::ortho
