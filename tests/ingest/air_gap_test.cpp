#include "core/ingest/air_gap.h"

#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

namespace divitor::ingest {

namespace {

Volume blocks(int slices, const std::vector<std::pair<int, int>>& ranges, double noiseSigma = 0, int seed = 1) {
  Volume v;
  v.size = {40, 40, slices};
  v.hu.assign(v.voxelCount(), -1000);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> noise(0, noiseSigma > 0 ? noiseSigma : 1);
  for (int k = 0; k < slices; ++k) {
    bool plaster = false;
    for (const auto& [a, b] : ranges) plaster = plaster || (k >= a && k < b);
    for (int j = 0; j < 40; ++j) {
      for (int i = 0; i < 40; ++i) {
        double hu = plaster && i >= 10 && i < 30 && j >= 10 && j < 30 ? 1200 : -1000;
        if (noiseSigma > 0) hu += noise(rng);
        v.hu[v.index(i, j, k)] = static_cast<int16_t>(hu);
      }
    }
  }
  return v;
}

}  // namespace

TEST(AirGap, FindsTheSlabBetweenTwoCasts) {
  const auto gap = findAirGap(blocks(60, {{3, 25}, {35, 57}}));
  ASSERT_TRUE(gap);
  EXPECT_EQ(gap->firstEmpty, 25);
  EXPECT_EQ(gap->lastEmpty, 34);
  EXPECT_EQ(gap->splitSlice, 30);
  EXPECT_TRUE(gap->lowSideIsMandible);  // +k is +z (superior): the low-k cast is the lower jaw
}

TEST(AirGap, ReversedSliceDirectionSwapsTheJaws) {
  Volume v = blocks(60, {{3, 25}, {35, 57}});
  v.axes[2] = Vec3{0, 0, -1};
  const auto gap = findAirGap(v);
  ASSERT_TRUE(gap);
  EXPECT_FALSE(gap->lowSideIsMandible);
}

TEST(AirGap, NoGapInOneCastOrEmptyVolume) {
  EXPECT_FALSE(findAirGap(blocks(60, {{3, 57}})));
  EXPECT_FALSE(findAirGap(blocks(60, {})));
  EXPECT_FALSE(findAirGap(Volume{}));
  // Empty margins at the ends are not gaps between casts.
  EXPECT_FALSE(findAirGap(blocks(60, {{20, 40}})));
}

TEST(AirGap, ThinCracksAndThinSlabsAreIgnored) {
  // A one-slice crack inside a cast, and a 2-slice sliver beyond the real gap.
  const auto gap = findAirGap(blocks(80, {{3, 20}, {21, 30}, {45, 70}, {75, 77}}));
  ASSERT_TRUE(gap);
  EXPECT_EQ(gap->firstEmpty, 30);
  EXPECT_EQ(gap->lastEmpty, 44);
}

TEST(AirGap, SurvivesScannerNoise) {
  const auto gap = findAirGap(blocks(60, {{3, 25}, {35, 57}}, 60.0, 7));
  ASSERT_TRUE(gap);
  EXPECT_EQ(gap->splitSlice, 30);
}

}  // namespace divitor::ingest
