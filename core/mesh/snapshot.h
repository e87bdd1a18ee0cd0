#pragma once
// Snapshots of a model for the patient's file: a small software rasteriser (z-buffer,
// Lambert shading, orthographic views) with a scale bar in mm and a text label. Needs
// no display or GPU, so it runs in the night batch.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/vec.h"
#include "core/mesh/mesh.h"

namespace divitor {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(Rgb, Rgb) = default;
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;  // row-major, top row first
  Rgb at(int x, int y) const { return pixels[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)]; }
  Rgb& at(int x, int y) { return pixels[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)]; }
};

// A viewing direction: `look` points from the eye into the scene, `up` is the image's
// up (made perpendicular to look). Right = look × up.
struct ViewDirection {
  Vec3 look{0, 0, -1};
  Vec3 up{0, -1, 0};
};

// Standard views in the model's frame (DICOM LPS: +x patient's left, +y posterior, +z
// superior; the cast's occlusal plane is the x–y plane, crowns towards +z):
//   occlusal: from +z looking down −z, anterior (−y) at the top;
//   frontal:  from anterior (−y) looking +y, superior (+z) up;
//   left:     from the patient's left (+x) looking −x;  right: from −x looking +x.
enum class StandardView { Occlusal, Frontal, Left, Right };
ViewDirection standardView(StandardView view);
const char* standardViewName(StandardView view);

// The orthographic projection of a snapshot: mm in the view plane to pixels.
struct Projection {
  Vec3 right, up, look;   // unit, right-handed
  Vec2 centre;            // view-plane coordinates (mm) of the image centre
  double mmPerPixel = 1;
  int width = 0, height = 0;
  // Pixel coordinates (x right, y down; pixel (i, j) covers [i, i+1) × [j, j+1)).
  Vec2 toPixel(Vec3 p) const;
  double depth(Vec3 p) const { return dot(p, look); }  // smaller is nearer
};

struct SnapshotOptions {
  int width = 1024, height = 768;
  double mmPerPixel = 0;   // 0: fit the model's projection with `margin` on each side
  double margin = 0.08;    // fraction of the image size
  bool smooth = true;      // Gouraud (vertex normals); false: flat per face
  std::string label;       // drawn at the top left, e.g. the exam code
  bool scaleBar = true;    // bottom left, a round length in mm
  Rgb background{255, 255, 255};
  Rgb model{226, 214, 190};  // plaster
  Rgb ink{0, 0, 0};          // scale bar and label
};

// @pre width, height in [16, 16384]; throws Usage otherwise.
Projection fitProjection(const Mesh& mesh, const ViewDirection& view, const SnapshotOptions& options);

struct Snapshot {
  RgbImage image;
  Projection projection;
  double scaleBarMm = 0;                  // 0 when not drawn
  int scaleBarX0 = 0, scaleBarX1 = 0, scaleBarY = 0;  // its pixel span and row
};

Snapshot renderSnapshot(const Mesh& mesh, const ViewDirection& view, const SnapshotOptions& options = {});

// Draws text with the built-in font, top-left corner at (x, y), each font pixel a
// scale × scale block; clipped to the image.
void drawText(RgbImage& image, int x, int y, std::string_view text, int scale, Rgb colour);

// PNG (OpenCV imgcodecs), written atomically; Io error naming the path on failure.
void writePng(const RgbImage& image, const std::filesystem::path& path);

}  // namespace divitor
