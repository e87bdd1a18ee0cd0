// PNG previews: written, decodable by libpng, with the windowed grey values of the middle slice.
#include "core/image/png_preview.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cstring>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

Volume ramp() {
  Volume v;
  v.size = {6, 4, 3};
  v.hu.resize(v.voxelCount());
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) v.hu[v.index(i, j, k)] = static_cast<int16_t>(-1200 + 600 * i + 10 * j + 1000 * k);
  return v;
}

std::vector<uint8_t> readGreyPng(const std::filesystem::path& path, int& width, int& height) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_file(&image, path.c_str())) << image.message;
  EXPECT_EQ(image.format & PNG_FORMAT_FLAG_COLOR, 0u) << "grey expected";
  image.format = PNG_FORMAT_GRAY;
  std::vector<uint8_t> pixels(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) << image.message;
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  return pixels;
}

TEST(PngPreview, WindowMapsLinearlyAndClamps) {
  const DisplayWindow w{0, 200};
  EXPECT_EQ(windowed(-100, w), 0);
  EXPECT_EQ(windowed(-5000, w), 0);
  EXPECT_EQ(windowed(100, w), 255);
  EXPECT_EQ(windowed(32767, w), 255);
  EXPECT_EQ(windowed(0, w), 128);
  EXPECT_EQ(windowed(-1000, kPlasterWindow), 0);
  EXPECT_EQ(windowed(2000, kPlasterWindow), 255);
}

TEST(PngPreview, WritesTheMiddleSliceAsDecodableGrey) {
  testing::TempDir dir;
  const Volume v = ramp();
  writePngPreview(v, dir / "p.png");
  int w = 0, h = 0;
  const auto pixels = readGreyPng(dir / "p.png", w, h);
  ASSERT_EQ(w, 6);
  ASSERT_EQ(h, 4);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 6; ++i) EXPECT_EQ(pixels[static_cast<size_t>(j * 6 + i)], windowed(v.at(i, j, 1), kPlasterWindow));
  EXPECT_FALSE(std::filesystem::exists(dir / "p.png.part"));
}

TEST(PngPreview, WritesAChosenSliceAndWindow) {
  testing::TempDir dir;
  const Volume v = ramp();
  writePngPreview(v, dir / "p.png", {40, 400}, 0);
  int w = 0, h = 0;
  const auto pixels = readGreyPng(dir / "p.png", w, h);
  EXPECT_EQ(pixels[2], windowed(v.at(2, 0, 0), {40, 400}));
}

TEST(PngPreview, RefusesBadArguments) {
  testing::TempDir dir;
  const Volume v = ramp();
  auto kindOf = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::Internal;
  };
  EXPECT_EQ(kindOf([&] { writePngPreview(v, dir / "p.png", {0, 0}); }), ErrorKind::Usage);
  EXPECT_EQ(kindOf([&] { writePngPreview(v, dir / "p.png", kPlasterWindow, 3); }), ErrorKind::Usage);
  EXPECT_EQ(kindOf([&] { writePngPreview(Volume{}, dir / "p.png"); }), ErrorKind::Usage);
  EXPECT_EQ(kindOf([&] { writePngPreview(v, "/nonexistent-dir/p.png"); }), ErrorKind::Io);
}

}  // namespace
}  // namespace divitor
