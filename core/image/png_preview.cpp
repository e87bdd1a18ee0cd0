#include "core/image/png_preview.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/error/error.h"

namespace divitor {

uint8_t windowed(int16_t hu, const DisplayWindow& window) {
  const double low = window.center - window.width / 2;
  const double t = (hu - low) / window.width;
  return static_cast<uint8_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0));
}

void writePngPreview(const Volume& volume, const std::filesystem::path& path, const DisplayWindow& window, int k) {
  if (volume.voxelCount() == 0 || volume.hu.size() != volume.voxelCount()) throwUsage("writePngPreview: empty volume");
  if (k < 0) k = volume.size[2] / 2;
  if (k >= volume.size[2]) throwUsage("writePngPreview: slice " + std::to_string(k) + " is outside the volume");
  if (!(window.width > 0) || !std::isfinite(window.center)) throwUsage("writePngPreview: the window width must be > 0");

  std::vector<uint8_t> grey(volume.sliceVoxels());
  const int16_t* slice = volume.slice(k);
  for (size_t i = 0; i < grey.size(); ++i) grey[i] = windowed(slice[i], window);

  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(volume.size[0]);
  image.height = static_cast<png_uint_32>(volume.size[1]);
  image.format = PNG_FORMAT_GRAY;
  const std::string temp = path.string() + ".part";
  if (!png_image_write_to_file(&image, temp.c_str(), 0, grey.data(), volume.size[0], nullptr)) {
    const std::string why = image.message;
    std::remove(temp.c_str());
    throwIo(path.string(), "cannot write the PNG: " + why);
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) throwIo(path.string(), "cannot rename " + temp + ": " + ec.message());
}

}  // namespace divitor
