// Slice ordering over synthetic instance headers: every issue code, the sort along the
// normal, spacing from positions, gantry tilt.
#include "core/dicom/slice_ordering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace divitor::dicom {
namespace {

InstanceHeader slice(const std::string& name, Vec3 position, std::array<double, 6> orientation = {1, 0, 0, 0, 1, 0}) {
  InstanceHeader h;
  h.fileName = name;
  h.sopInstanceUid = "1.2.826.0.1.3680043.2.1." + std::to_string(std::hash<std::string>{}(name) % 100000);
  h.instanceNumber = 1;  // as in the CERR jaw series: never used for ordering
  h.position = position;
  h.positionSource = GeometrySource::Standard;
  h.orientation = orientation;
  h.orientationSource = GeometrySource::Standard;
  h.pixelSpacing = std::array<double, 2>{0.5, 0.4};
  h.pixelSpacingSource = GeometrySource::Standard;
  h.sliceThickness = 1.25;
  h.pixel = {4, 3, 16, 12, 11, false, 1, "MONOCHROME2"};
  return h;
}

std::vector<InstanceHeader> axialStack(const std::vector<double>& zs) {
  std::vector<InstanceHeader> out;
  for (size_t i = 0; i < zs.size(); ++i) out.push_back(slice("s" + std::to_string(i), {-100, -80, zs[i]}));
  return out;
}

const SeriesIssue* findIssue(const SliceOrdering& o, const std::string& code) {
  for (const auto& i : o.issues)
    if (i.code == code) return &i;
  return nullptr;
}

std::string codes(const SliceOrdering& o) {
  std::string s;
  for (const auto& i : o.issues) s += (i.severity == Severity::Error ? "E:" : "W:") + i.code + " ";
  return s;
}

void expectIssue(const SliceOrdering& o, const std::string& code, Severity severity) {
  const SeriesIssue* i = findIssue(o, code);
  ASSERT_NE(i, nullptr) << "expected " << code << ", got " << codes(o);
  EXPECT_EQ(i->severity, severity) << i->message;
}

void expectNear(Vec3 a, Vec3 b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(SliceOrdering, SortsShuffledSlicesAndTakesSpacingFromPositions) {
  std::vector<double> zs;
  for (int i = 0; i < 20; ++i) zs.push_back(10 + 0.8 * i);
  auto in = axialStack(zs);
  std::mt19937 rng(7);
  std::shuffle(in.begin(), in.end(), rng);
  const auto o = orderSlices(in);
  ASSERT_TRUE(o.ok()) << codes(o);
  EXPECT_TRUE(o.issues.empty()) << codes(o);
  ASSERT_EQ(o.order.size(), 20u);
  for (size_t n = 0; n + 1 < o.order.size(); ++n) EXPECT_LT(in[o.order[n]].position->z, in[o.order[n + 1]].position->z);
  const auto& g = o.geometry;
  EXPECT_TRUE(g.valid);
  EXPECT_EQ(g.size, (std::array<int, 3>{3, 4, 20}));
  EXPECT_NEAR(g.spacing.z, 0.8, 1e-12);  // not SliceThickness 1.25
  EXPECT_DOUBLE_EQ(g.spacing.x, 0.4);   // column spacing: second PixelSpacing value
  EXPECT_DOUBLE_EQ(g.spacing.y, 0.5);
  expectNear(g.origin, {-100, -80, 10});
  expectNear(g.axes[2], {0, 0, 1});
  ASSERT_TRUE(g.gantryTilt.has_value());
  EXPECT_EQ(*g.gantryTilt, 0.0);
  for (size_t n = 0; n < o.sliceIndex.size(); ++n) EXPECT_EQ(o.sliceIndex[n], static_cast<int>(n));
}

TEST(SliceOrdering, SortsAlongTheNormalNotAlongZ) {
  // Sagittal: rows along +y, columns along -z; normal = row × column = -x.
  std::vector<InstanceHeader> in;
  for (int i : {3, 0, 2, 1}) in.push_back(slice("sag" + std::to_string(i), {5.0 * i, -20, 30}, {0, 1, 0, 0, 0, -1}));
  const auto o = orderSlices(in);
  ASSERT_TRUE(o.ok()) << codes(o);
  expectNear(o.geometry.axes[2], {-1, 0, 0});
  expectNear(o.geometry.origin, {15, -20, 30});  // the largest x comes first along -x
  EXPECT_NEAR(o.geometry.spacing.z, 5, 1e-12);
  EXPECT_EQ(in[o.order.back()].fileName, "sag0");
}

TEST(SliceOrdering, FloatingPointNoiseInPositionsIsNoIssue) {
  const auto o = orderSlices(axialStack({0, 0.5000004, 0.9999997, 1.5000002, 2.0}));
  ASSERT_TRUE(o.ok());
  EXPECT_TRUE(o.issues.empty()) << codes(o);
  EXPECT_NEAR(o.geometry.spacing.z, 0.5, 1e-9);
}

TEST(SliceOrdering, MissingSlicesAreAnErrorNamingTheGap) {
  const auto o = orderSlices(axialStack({0, 1, 2, 4, 5, 8}));
  EXPECT_FALSE(o.ok());
  EXPECT_FALSE(o.geometry.valid);
  expectIssue(o, "missing-slices", Severity::Error);
  const std::string& m = findIssue(o, "missing-slices")->message;
  EXPECT_NE(m.find("3 slice(s) missing"), std::string::npos) << m;
  EXPECT_NE(m.find("s2 (2 mm) and s3 (4 mm)"), std::string::npos) << m;
  EXPECT_NE(m.find("2 between s4 (5 mm) and s5 (8 mm)"), std::string::npos) << m;
}

TEST(SliceOrdering, MissingSlicesAllowedLeaveGapsInTheSliceIndex) {
  SliceOrderingOptions options;
  options.allowMissingSlices = true;
  const auto o = orderSlices(axialStack({0, 1, 2, 4, 5}), options);
  ASSERT_TRUE(o.ok()) << codes(o);
  expectIssue(o, "missing-slices", Severity::Warning);
  EXPECT_EQ(o.sliceIndex, (std::vector<int>{0, 1, 2, 4, 5}));
  EXPECT_EQ(o.geometry.size[2], 6);
  EXPECT_NEAR(o.geometry.spacing.z, 1.0, 1e-12);
}

TEST(SliceOrdering, SlightlyUnevenSpacingIsAWarningAndUsesTheMeanStep) {
  const auto o = orderSlices(axialStack({0, 1, 2.05, 3, 4.0}));
  ASSERT_TRUE(o.ok()) << codes(o);
  expectIssue(o, "uneven-spacing", Severity::Warning);
  EXPECT_NEAR(o.geometry.spacing.z, 1.0, 1e-12);
  EXPECT_NE(findIssue(o, "uneven-spacing")->message.find("s2"), std::string::npos);
}

TEST(SliceOrdering, UnevenSpacingBeyondToleranceIsAnError) {
  const auto o = orderSlices(axialStack({0, 1, 2, 3.5, 4.5, 5.5}));
  EXPECT_FALSE(o.ok());
  expectIssue(o, "uneven-spacing", Severity::Error);
  EXPECT_EQ(findIssue(o, "missing-slices"), nullptr);
}

TEST(SliceOrdering, TheToleranceIsAnOption) {
  SliceOrderingOptions strict;
  strict.unevenTolerance = 0.02;
  EXPECT_FALSE(orderSlices(axialStack({0, 1, 2.05, 3, 4.0}), strict).ok());
}

TEST(SliceOrdering, DuplicatePositionWithDifferentPixelsIsAnError) {
  auto in = axialStack({0, 1, 2, 3});
  in.push_back(slice("other-at-2", {-100, -80, 2}));
  const auto o = orderSlices(in, {}, [](size_t, size_t) { return false; });
  EXPECT_FALSE(o.ok());
  expectIssue(o, "duplicate-position", Severity::Error);
  const std::string& m = findIssue(o, "duplicate-position")->message;
  EXPECT_NE(m.find("s2"), std::string::npos) << m;
  EXPECT_NE(m.find("other-at-2"), std::string::npos) << m;
}

TEST(SliceOrdering, DuplicateWithoutPixelComparisonCountsAsDifferent) {
  auto in = axialStack({0, 1, 2});
  in.push_back(slice("other-at-1", {-100, -80, 1}));
  EXPECT_FALSE(orderSlices(in).ok());
}

TEST(SliceOrdering, IdenticalDuplicatesAreDroppedWithAWarning) {
  auto in = axialStack({0, 1, 2, 3});
  InstanceHeader copy = in[1];
  copy.fileName = "s1-copy";  // same SOP instance received twice
  in.push_back(copy);
  in.push_back(slice("same-pixels-at-3", {-100, -80, 3}));
  int comparisons = 0;
  const auto o = orderSlices(in, {}, [&](size_t a, size_t b) {
    ++comparisons;
    return (in[a].fileName == "s3" && in[b].fileName == "same-pixels-at-3") ||
           (in[b].fileName == "s3" && in[a].fileName == "same-pixels-at-3");
  });
  ASSERT_TRUE(o.ok()) << codes(o);
  EXPECT_EQ(comparisons, 1);  // the same SOP instance needs no pixel comparison
  EXPECT_EQ(o.order.size(), 4u);
  EXPECT_EQ(o.geometry.size[2], 4);
  expectIssue(o, "duplicate-position", Severity::Warning);
}

TEST(SliceOrdering, MixedOrientationIsAnError) {
  auto in = axialStack({0, 1, 2});
  in.push_back(slice("localizer", {0, 0, 3}, {0, 1, 0, 0, 0, -1}));
  const auto o = orderSlices(in);
  EXPECT_FALSE(o.ok());
  expectIssue(o, "mixed-orientation", Severity::Error);
  EXPECT_NE(findIssue(o, "mixed-orientation")->message.find("localizer"), std::string::npos);
}

TEST(SliceOrdering, InvalidOrientationIsAnError) {
  auto in = axialStack({0, 1});
  in[1].orientation = std::array<double, 6>{1, 0, 0, 1, 0, 0};  // parallel row and column
  expectIssue(orderSlices(in), "invalid-orientation", Severity::Error);
  in[1].orientation.reset();
  expectIssue(orderSlices(in), "missing-orientation", Severity::Error);
}

TEST(SliceOrdering, MixedSizeIsAnError) {
  auto in = axialStack({0, 1, 2});
  in[2].pixel.columns = 5;
  const auto o = orderSlices(in);
  expectIssue(o, "mixed-size", Severity::Error);
  EXPECT_NE(findIssue(o, "mixed-size")->message.find("s2"), std::string::npos);
  in[2].pixel.columns = 0;
  expectIssue(orderSlices(in), "invalid-size", Severity::Error);
}

TEST(SliceOrdering, MixedPixelSpacingIsAnError) {
  auto in = axialStack({0, 1, 2});
  in[1].pixelSpacing = std::array<double, 2>{0.5, 0.41};
  expectIssue(orderSlices(in), "mixed-pixel-spacing", Severity::Error);
  in[1].pixelSpacing = std::array<double, 2>{0.5, -0.4};
  expectIssue(orderSlices(in), "invalid-pixel-spacing", Severity::Error);
  in[1].pixelSpacing = std::array<double, 2>{0.5, std::nan("")};
  expectIssue(orderSlices(in), "invalid-pixel-spacing", Severity::Error);
  in[1].pixelSpacing.reset();
  expectIssue(orderSlices(in), "missing-pixel-spacing", Severity::Error);
}

TEST(SliceOrdering, MixedBitDepthIsOnlyAWarningButMixedSamplesAnError) {
  auto in = axialStack({0, 1, 2});
  in[1].pixel.bitsStored = 13;  // as in the CERR series: 12 and 13 bits stored
  in[1].pixel.highBit = 12;
  const auto o = orderSlices(in);
  EXPECT_TRUE(o.ok()) << codes(o);
  expectIssue(o, "mixed-pixel-encoding", Severity::Warning);
  in[2].pixel.samplesPerPixel = 3;
  expectIssue(orderSlices(in), "mixed-pixel-encoding", Severity::Error);
}

TEST(SliceOrdering, MixedSliceThicknessIsAWarning) {
  auto in = axialStack({0, 1, 2});
  in[2].sliceThickness = 7.0;
  const auto o = orderSlices(in);
  EXPECT_TRUE(o.ok());
  expectIssue(o, "mixed-slice-thickness", Severity::Warning);
}

TEST(SliceOrdering, GantryTiltIsNotedAndKFollowsTheStack) {
  // Columns tilted by 18.5° in the y–z plane (as on the GE HiSpeed series); positions
  // advance along z only, 4.22 mm apart, i.e. 4 mm along the normal.
  const double t = 18.5 * std::numbers::pi / 180;
  const std::array<double, 6> tilted{1, 0, 0, 0, std::cos(t), -std::sin(t)};
  const double step = 4.0 / std::cos(t);
  std::vector<InstanceHeader> in;
  for (int i : {2, 0, 3, 1, 4}) {
    in.push_back(slice("t" + std::to_string(i), {-125, -123.54, 5.836 + step * i}, tilted));
    in.back().gantryTilt = 18.5;
  }
  const auto o = orderSlices(in);
  ASSERT_TRUE(o.ok()) << codes(o);
  expectIssue(o, "gantry-tilt", Severity::Warning);
  const auto& g = o.geometry;
  ASSERT_TRUE(g.gantryTilt.has_value());
  EXPECT_NEAR(*g.gantryTilt, 18.5, 1e-9);
  expectNear(g.axes[2], {0, 0, 1});
  EXPECT_NEAR(g.spacing.z, step, 1e-9);  // distance between positions, not along the normal
  // k steps land exactly on the slice positions.
  for (size_t n = 0; n < o.order.size(); ++n)
    expectNear(g.origin + g.axes[2] * (g.spacing.z * o.sliceIndex[n]), *in[o.order[n]].position, 1e-9);
}

TEST(SliceOrdering, PositionsOffTheStackLineAreAnError) {
  auto in = axialStack({0, 1, 2, 3, 4});
  in[2].position->x += 3;  // 7.5 pixels sideways
  const auto o = orderSlices(in);
  expectIssue(o, "non-collinear-positions", Severity::Error);
  EXPECT_NE(findIssue(o, "non-collinear-positions")->message.find("s2"), std::string::npos);
}

TEST(SliceOrdering, SomeMissingPositionsAreAnError) {
  auto in = axialStack({0, 1, 2});
  in[1].position.reset();
  const auto o = orderSlices(in);
  expectIssue(o, "missing-position", Severity::Error);
  EXPECT_NE(findIssue(o, "missing-position")->message.find("s1"), std::string::npos);
}

TEST(SliceOrdering, NoPositionsFallBackToSliceLocationWithAWarning) {
  auto in = axialStack({0, 1, 2});
  for (size_t i = 0; i < in.size(); ++i) {
    in[i].position.reset();
    in[i].sliceLocation = 30.0 - 2.0 * static_cast<double>(i);
  }
  const auto o = orderSlices(in);
  ASSERT_TRUE(o.ok()) << codes(o);
  expectIssue(o, "position-from-slice-location", Severity::Warning);
  EXPECT_EQ(in[o.order.front()].fileName, "s2");
  EXPECT_NEAR(o.geometry.spacing.z, 2.0, 1e-12);
  expectNear(o.geometry.origin, {0, 0, 26});
  in[0].sliceLocation.reset();
  expectIssue(orderSlices(in), "missing-position", Severity::Error);
}

TEST(SliceOrdering, NonFinitePositionIsAnError) {
  auto in = axialStack({0, 1, 2});
  in[1].position->z = std::numeric_limits<double>::infinity();
  expectIssue(orderSlices(in), "invalid-position", Severity::Error);
}

TEST(SliceOrdering, SingleSliceTakesSpacingFromSliceThicknessWithAWarning) {
  auto in = axialStack({7});
  auto o = orderSlices(in);
  ASSERT_TRUE(o.ok());
  expectIssue(o, "single-slice", Severity::Warning);
  EXPECT_EQ(o.geometry.size[2], 1);
  EXPECT_DOUBLE_EQ(o.geometry.spacing.z, 1.25);
  EXPECT_FALSE(o.geometry.gantryTilt.has_value());
  in[0].sliceThickness.reset();
  o = orderSlices(in);
  ASSERT_TRUE(o.ok());
  EXPECT_DOUBLE_EQ(o.geometry.spacing.z, 1.0);
  EXPECT_NE(findIssue(o, "single-slice")->message.find("assumed"), std::string::npos);
}

TEST(SliceOrdering, NoInstancesIsAnError) { expectIssue(orderSlices({}), "no-instances", Severity::Error); }

TEST(SliceOrdering, GroupsBySeriesUid) {
  const auto groups = groupBySeries({"1.2", "1.3", "1.2", ""});
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups.at("1.2"), (std::vector<size_t>{0, 2}));
  EXPECT_EQ(groups.at(""), (std::vector<size_t>{3}));
}

TEST(SliceOrdering, DescribesInstancesByFileAndFrame) {
  InstanceHeader h;
  h.sopInstanceUid = "1.2.3";
  EXPECT_EQ(describeInstance(h), "1.2.3");
  h.fileName = "ct.dcm";
  h.frame = 2;
  EXPECT_EQ(describeInstance(h), "ct.dcm frame 2");
}

}  // namespace
}  // namespace divitor::dicom
