#include "core/mesh/snapshot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/error/error.h"
#include "core/mesh/bitmap_font.h"
#include "core/mesh/primitives.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

size_t countNot(const RgbImage& img, Rgb background, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = img.width;
  if (y1 < 0) y1 = img.height;
  size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += !(img.at(x, y) == background);
  return n;
}

Mesh append(Mesh a, const Mesh& b) {
  const auto base = static_cast<uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Triangle t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}

TEST(Snapshot, SphereCoversPiRSquared) {
  const Mesh sphere = makeUvSphere({3, -4, 5}, 10, 64, 128);
  SnapshotOptions o;
  o.width = 400;
  o.height = 300;
  o.mmPerPixel = 0.1;
  o.scaleBar = false;
  for (StandardView v : {StandardView::Occlusal, StandardView::Frontal, StandardView::Left, StandardView::Right}) {
    SCOPED_TRACE(standardViewName(v));
    const Snapshot s = renderSnapshot(sphere, standardView(v), o);
    const double expected = std::numbers::pi * 100 * 100 / (400.0 * 300.0);
    const double covered = static_cast<double>(countNot(s.image, o.background)) / (400.0 * 300.0);
    EXPECT_NEAR(covered, expected, 0.02 * expected);
    // Centred: the silhouette spans 100 px either side of the centre, not more.
    EXPECT_FALSE(s.image.at(200, 150) == o.background);
    EXPECT_FALSE(s.image.at(200 + 97, 150) == o.background);
    EXPECT_TRUE(s.image.at(200 + 103, 150) == o.background);
    EXPECT_TRUE(s.image.at(200, 150 - 103) == o.background);
  }
}

TEST(Snapshot, SilhouetteIsWhereTheModelIs) {
  // A sphere with a small box on the patient's left (+x) and anterior (−y) side.
  const Mesh scene = append(makeUvSphere({0, 0, 0}, 10, 32, 64), makeBox({20, -22, -2}, {24, -18, 2}));
  SnapshotOptions o;
  o.width = 600;
  o.height = 600;
  o.scaleBar = false;
  const Snapshot occlusal = renderSnapshot(scene, standardView(StandardView::Occlusal), o);
  const Vec2 box = occlusal.projection.toPixel({22, -20, 2});
  const Vec2 ball = occlusal.projection.toPixel({0, 0, 10});
  // Looking down with anterior at the top, the patient's left is on the image's left.
  EXPECT_LT(box.x, ball.x);
  EXPECT_LT(box.y, ball.y);
  EXPECT_FALSE(occlusal.image.at(static_cast<int>(box.x), static_cast<int>(box.y)) == o.background);
  EXPECT_FALSE(occlusal.image.at(static_cast<int>(ball.x), static_cast<int>(ball.y)) == o.background);
  // Between them: empty.
  const Vec2 gap = occlusal.projection.toPixel({16, -15, 0});
  EXPECT_TRUE(occlusal.image.at(static_cast<int>(gap.x), static_cast<int>(gap.y)) == o.background);
  // The fit leaves the margin free and uses the rest.
  EXPECT_EQ(countNot(occlusal.image, o.background, 0, 0, 600, 40), 0u);
  EXPECT_EQ(countNot(occlusal.image, o.background, 0, 0, 40, 600), 0u);
  EXPECT_GT(countNot(occlusal.image, o.background, 0, 0, 60, 600), 0u);
  // Frontal: facing the patient, their left is on the image's right.
  const Snapshot frontal = renderSnapshot(scene, standardView(StandardView::Frontal), o);
  EXPECT_GT(frontal.projection.toPixel({22, -20, 0}).x, frontal.projection.toPixel({0, 0, 0}).x);
  // The nearer surface wins the z-buffer: the sphere's top is brighter than the box seen
  // through it would be, and shading varies (Lambert, not a flat fill).
  const Rgb centre = occlusal.image.at(static_cast<int>(ball.x), static_cast<int>(ball.y));
  const Vec2 rim = occlusal.projection.toPixel({9.5, 0, 0});
  const Rgb edge = occlusal.image.at(static_cast<int>(rim.x), static_cast<int>(rim.y));
  EXPECT_GT(centre.r + centre.g + centre.b, edge.r + edge.g + edge.b);
}

TEST(Snapshot, ScaleBarAndLabel) {
  const Mesh box = makeBox({0, 0, 0}, {40, 30, 10});
  SnapshotOptions o;
  o.width = 800;
  o.height = 600;
  o.label = "EX-2026-0042";
  o.smooth = false;
  const Snapshot s = renderSnapshot(box, standardView(StandardView::Occlusal), o);
  ASSERT_GT(s.scaleBarMm, 0);
  // A round length, drawn at its true size.
  const double mantissa = s.scaleBarMm / std::pow(10.0, std::floor(std::log10(s.scaleBarMm)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9);
  EXPECT_NEAR((s.scaleBarX1 - s.scaleBarX0) * s.projection.mmPerPixel, s.scaleBarMm, s.projection.mmPerPixel);
  EXPECT_LE(s.scaleBarX1 - s.scaleBarX0, 800 / 4 + 1);
  for (int x = s.scaleBarX0; x < s.scaleBarX1; ++x) ASSERT_TRUE(s.image.at(x, s.scaleBarY - 1) == o.ink) << x;
  // "NN mm" written above the bar, the label at the top left.
  EXPECT_GT(countNot(s.image, o.background, s.scaleBarX0, s.scaleBarY - 40, s.scaleBarX1, s.scaleBarY - 8), 20u);
  const size_t labelInk = countNot(s.image, o.background, 0, 0, 20 + textWidth(o.label, 2), 40);
  EXPECT_GT(labelInk, 100u);
  SnapshotOptions bare = o;
  bare.label.clear();
  bare.scaleBar = false;
  const Snapshot plain = renderSnapshot(box, standardView(StandardView::Occlusal), bare);
  EXPECT_EQ(countNot(plain.image, o.background, 0, 0, 20 + textWidth(o.label, 2), 40), 0u);
  EXPECT_EQ(plain.scaleBarMm, 0);
}

TEST(Snapshot, AnyViewAndPng) {
  testing::TempDir dir;
  const Mesh torus = makeTorus({0, 0, 0}, 10, 3, 48, 24);
  const Snapshot s = renderSnapshot(torus, {{1, 1, -1}, {0, 0, 1}}, {});
  writePng(s.image, dir / "torus.png");
  const cv::Mat back = cv::imread((dir / "torus.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, s.image.width);
  EXPECT_EQ(back.rows, s.image.height);
  const Rgb c = s.image.at(s.image.width / 3, s.image.height / 2);
  const cv::Vec3b p = back.at<cv::Vec3b>(s.image.height / 2, s.image.width / 3);
  EXPECT_EQ(p[0], c.b);
  EXPECT_EQ(p[2], c.r);
  // The hole of the torus, seen obliquely, still shows the background at the centre.
  EXPECT_TRUE(s.image.at(s.image.width / 2, s.image.height / 2) == SnapshotOptions{}.background);
  EXPECT_THROW(writePng(s.image, dir / "missing-dir" / "x.png"), Error);
  EXPECT_THROW(renderSnapshot(torus, {{0, 0, 1}, {0, 0, 1}}, {}), Error);
  SnapshotOptions tiny;
  tiny.width = 4;
  EXPECT_THROW(renderSnapshot(torus, standardView(StandardView::Left), tiny), Error);
}

TEST(BitmapFont, GlyphsAreDistinct) {
  const std::string chars = std::string("0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ-.:/_()+=#?") + kSmallM;
  for (size_t i = 0; i < chars.size(); ++i)
    for (size_t j = i + 1; j < chars.size(); ++j) EXPECT_NE(glyphRows(chars[i]), glyphRows(chars[j])) << chars[i] << chars[j];
  EXPECT_EQ(glyphRows('a'), glyphRows('A'));
  EXPECT_EQ(glyphRows('m'), glyphRows('M'));
  EXPECT_EQ(glyphRows('~'), glyphRows('?'));
  EXPECT_EQ(textWidth("AB", 2), 22);
}

}  // namespace
}  // namespace divitor
