#include "core/image/volume_crop.h"

#include <gtest/gtest.h>

namespace divitor {
namespace {

Volume airVolume(int ni, int nj, int nk) {
  Volume v;
  v.size = {ni, nj, nk};
  v.spacing = {0.5, 0.5, 1.0};
  v.origin = {-10, 20, 5};
  v.hu.assign(v.voxelCount(), -1000);
  return v;
}

void fillBlock(Volume& v, std::array<int, 3> lo, std::array<int, 3> hi, int16_t hu) {
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) v.hu[v.index(i, j, k)] = hu;
}

TEST(MaterialBox, IsTheBlockWidenedByTheMarginInVoxelsOfEachAxis) {
  Volume v = airVolume(40, 30, 20);
  fillBlock(v, {10, 8, 6}, {19, 15, 11}, 1200);
  const VoxelBox box = materialBox(v, 300, 1.0);  // 2 voxels in-plane, 1 slice
  EXPECT_EQ(box.lo, (std::array<int, 3>{8, 6, 5}));
  EXPECT_EQ(box.hi, (std::array<int, 3>{21, 17, 12}));
}

TEST(MaterialBox, IsClampedToTheVolume) {
  Volume v = airVolume(20, 20, 10);
  fillBlock(v, {0, 3, 0}, {19, 5, 9}, 1200);
  const VoxelBox box = materialBox(v, 300, 5.0);
  EXPECT_EQ(box.lo, (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(box.hi, (std::array<int, 3>{19, 15, 9}));
}

TEST(MaterialBox, IgnoresLoneNoiseVoxelsInTheAir) {
  Volume v = airVolume(40, 40, 20);
  fillBlock(v, {15, 15, 5}, {24, 24, 14}, 1200);
  v.hu[v.index(0, 0, 0)] = 2000;
  v.hu[v.index(39, 39, 19)] = 2000;
  const VoxelBox box = materialBox(v, 300, 0.0);
  EXPECT_EQ(box.lo, (std::array<int, 3>{15, 15, 5}));
  EXPECT_EQ(box.hi, (std::array<int, 3>{24, 24, 14}));
}

TEST(MaterialBox, IsEmptyForAVolumeOfAir) {
  EXPECT_TRUE(materialBox(airVolume(10, 10, 4), 300, 2.0).empty());
}

TEST(CropVolume, KeepsTheVoxelsWhereTheyWereInPatientSpace) {
  Volume v = airVolume(12, 10, 6);
  v.axes = {Vec3{0, 1, 0}, Vec3{-1, 0, 0}, Vec3{0, 0, 1}};
  for (size_t n = 0; n < v.hu.size(); ++n) v.hu[n] = static_cast<int16_t>(n);
  VoxelBox box;
  box.lo = {3, 2, 1};
  box.hi = {8, 6, 4};
  const Volume c = cropVolume(v, box);
  ASSERT_EQ(c.size, (std::array<int, 3>{6, 5, 4}));
  ASSERT_EQ(c.hu.size(), c.voxelCount());
  for (int k = 0; k < c.size[2]; ++k)
    for (int j = 0; j < c.size[1]; ++j)
      for (int i = 0; i < c.size[0]; ++i) {
        ASSERT_EQ(c.at(i, j, k), v.at(i + 3, j + 2, k + 1));
        const Vec3 a = c.toPatient(i, j, k), b = v.toPatient(i + 3, j + 2, k + 1);
        ASSERT_NEAR(a.x, b.x, 1e-9);
        ASSERT_NEAR(a.y, b.y, 1e-9);
        ASSERT_NEAR(a.z, b.z, 1e-9);
      }
}

}  // namespace
}  // namespace divitor
