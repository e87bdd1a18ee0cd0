#include "core/mesh/snapshot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error/error.h"
#include "core/mesh/binary_io.h"
#include "core/mesh/bitmap_font.h"
#include "core/mesh/normals.h"

namespace divitor {

ViewDirection standardView(StandardView v) {
  switch (v) {
    case StandardView::Occlusal: return {{0, 0, -1}, {0, -1, 0}};
    case StandardView::Frontal: return {{0, 1, 0}, {0, 0, 1}};
    case StandardView::Left: return {{-1, 0, 0}, {0, 0, 1}};
    case StandardView::Right: return {{1, 0, 0}, {0, 0, 1}};
  }
  return {};
}

const char* standardViewName(StandardView v) {
  switch (v) {
    case StandardView::Occlusal: return "occlusal";
    case StandardView::Frontal: return "frontal";
    case StandardView::Left: return "left";
    case StandardView::Right: return "right";
  }
  return "?";
}

Vec2 Projection::toPixel(Vec3 p) const {
  return {width / 2.0 + (dot(p, right) - centre.x) / mmPerPixel, height / 2.0 - (dot(p, up) - centre.y) / mmPerPixel};
}

namespace {

void checkOptions(const SnapshotOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
    throwUsage("snapshot: image size must be within 16..16384 pixels");
  if (!(o.mmPerPixel >= 0) || !std::isfinite(o.mmPerPixel)) throwUsage("snapshot: mm per pixel must be >= 0");
  if (!(o.margin >= 0 && o.margin < 0.5)) throwUsage("snapshot: margin must be in [0, 0.5)");
}

// The largest round length (1, 2 or 5 × 10^k mm) not longer than `maxMm`.
double roundLength(double maxMm) {
  double unit = std::pow(10.0, std::floor(std::log10(maxMm)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * unit <= maxMm) return m * unit;
  return unit / 2;
}

std::string formatMm(double mm) {
  char buf[32];
  std::snprintf(buf, sizeof buf, mm >= 1 ? "%.0f " : "%.1f ", mm);
  return std::string(buf) + kSmallM + kSmallM;
}

void fillRect(RgbImage& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) img.at(x, y) = c;
}

Rgb shade(Rgb base, double intensity) {
  auto ch = [&](uint8_t v) { return static_cast<uint8_t>(std::clamp(std::lround(v * intensity), 0L, 255L)); };
  return {ch(base.r), ch(base.g), ch(base.b)};
}

// Lambert with a light slightly above-left of the viewer; two-sided, so that open meshes
// (a cut left open) show their inside too.
double lambert(Vec3 n, Vec3 light) { return 0.22 + 0.78 * std::abs(dot(n, light)); }

}  // namespace

Projection fitProjection(const Mesh& mesh, const ViewDirection& view, const SnapshotOptions& o) {
  checkOptions(o);
  Projection p;
  p.look = normalized(view.look);
  if (!(norm(p.look) > 0)) throwUsage("snapshot: view direction is zero");
  const Vec3 upRaw = view.up - p.look * dot(view.up, p.look);
  if (!(norm(upRaw) > 1e-9)) throwUsage("snapshot: up is parallel to the view direction");
  p.up = normalized(upRaw);
  p.right = cross(p.look, p.up);
  p.width = o.width;
  p.height = o.height;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Triangle& t : mesh.triangles)
    for (uint32_t i : t) {
      const Vec3 v = mesh.vertices[i];
      x0 = std::min(x0, dot(v, p.right));
      x1 = std::max(x1, dot(v, p.right));
      y0 = std::min(y0, dot(v, p.up));
      y1 = std::max(y1, dot(v, p.up));
    }
  if (!(x1 >= x0)) {
    x0 = x1 = y0 = y1 = 0;
  }
  p.centre = {(x0 + x1) / 2, (y0 + y1) / 2};
  if (o.mmPerPixel > 0) {
    p.mmPerPixel = o.mmPerPixel;
  } else {
    const double usableW = o.width * (1 - 2 * o.margin), usableH = o.height * (1 - 2 * o.margin);
    p.mmPerPixel = std::max({(x1 - x0) / usableW, (y1 - y0) / usableH, 1e-6});
  }
  return p;
}

Snapshot renderSnapshot(const Mesh& mesh, const ViewDirection& view, const SnapshotOptions& o) {
  Snapshot s;
  s.projection = fitProjection(mesh, view, o);
  const Projection& P = s.projection;
  RgbImage& img = s.image;
  img.width = o.width;
  img.height = o.height;
  img.pixels.assign(static_cast<size_t>(o.width) * static_cast<size_t>(o.height), o.background);
  std::vector<double> zbuffer(img.pixels.size(), std::numeric_limits<double>::infinity());

  const Vec3 light = normalized(-P.look + P.up * 0.35 - P.right * 0.25);
  std::vector<double> vertexLight;
  if (o.smooth) {
    const std::vector<Vec3> n = vertexNormals(mesh);
    vertexLight.resize(n.size());
    for (size_t i = 0; i < n.size(); ++i) vertexLight[i] = lambert(n[i], light);
  }
  std::vector<Vec2> screen(mesh.vertices.size());
  std::vector<double> depth(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    screen[i] = P.toPixel(mesh.vertices[i]);
    depth[i] = P.depth(mesh.vertices[i]);
  }

  for (const Triangle& t : mesh.triangles) {
    const Vec2 a = screen[t[0]], b = screen[t[1]], c = screen[t[2]];
    const double area = cross(b - a, c - a);
    if (area == 0 || !std::isfinite(area)) continue;
    const double flat = o.smooth ? 0 : lambert(normalized(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                                                 mesh.vertices[t[2]] - mesh.vertices[t[0]])),
                                               light);
    const int xs = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int xe = std::min(img.width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int ys = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int ye = std::min(img.height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = ys; y <= ye; ++y)
      for (int x = xs; x <= xe; ++x) {
        // Barycentric coordinates of the pixel centre; covered when all have the sign of the area.
        const Vec2 q{x + 0.5, y + 0.5};
        const double w0 = cross(c - b, q - b) / area, w1 = cross(a - c, q - c) / area, w2 = cross(b - a, q - a) / area;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * depth[t[0]] + w1 * depth[t[1]] + w2 * depth[t[2]];
        const size_t k = static_cast<size_t>(y) * static_cast<size_t>(img.width) + static_cast<size_t>(x);
        if (z >= zbuffer[k]) continue;
        zbuffer[k] = z;
        const double light01 = o.smooth ? w0 * vertexLight[t[0]] + w1 * vertexLight[t[1]] + w2 * vertexLight[t[2]] : flat;
        img.pixels[k] = shade(o.model, light01);
      }
  }

  const int fontScale = std::max(1, std::min(o.width, o.height) / 300);
  if (o.scaleBar) {
    const int margin = 6 * fontScale + 8;
    s.scaleBarMm = roundLength(0.25 * o.width * P.mmPerPixel);
    const int lengthPx = static_cast<int>(std::lround(s.scaleBarMm / P.mmPerPixel));
    s.scaleBarX0 = margin;
    s.scaleBarX1 = margin + lengthPx;
    s.scaleBarY = o.height - margin;
    const int thick = std::max(2, fontScale * 2);
    fillRect(img, s.scaleBarX0, s.scaleBarY - thick, s.scaleBarX1, s.scaleBarY, o.ink);
    fillRect(img, s.scaleBarX0, s.scaleBarY - 4 * thick, s.scaleBarX0 + thick, s.scaleBarY, o.ink);
    fillRect(img, s.scaleBarX1 - thick, s.scaleBarY - 4 * thick, s.scaleBarX1, s.scaleBarY, o.ink);
    drawText(img, s.scaleBarX0 + 2 * thick, s.scaleBarY - 4 * thick - kGlyphHeight * fontScale - fontScale,
             formatMm(s.scaleBarMm), fontScale, o.ink);
  }
  if (!o.label.empty()) drawText(img, 6 * fontScale + 8, 6 * fontScale + 8, o.label, fontScale, o.ink);
  return s;
}

void drawText(RgbImage& img, int x, int y, std::string_view text, int scale, Rgb colour) {
  for (char ch : text) {
    const auto rows = glyphRows(ch);
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[static_cast<size_t>(r)] & (1u << (kGlyphWidth - 1 - col)))
          fillRect(img, x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, colour);
    x += (kGlyphWidth + 1) * scale;
  }
}

void writePng(const RgbImage& image, const std::filesystem::path& path) {
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Rgb c = image.at(x, y);
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(c.b, c.g, c.r);
    }
  std::vector<uchar> png;
  try {
    if (!cv::imencode(".png", bgr, png)) throwIo(path.string(), "PNG encoding failed");
  } catch (const cv::Exception& e) {
    throwIo(path.string(), std::string("PNG encoding failed: ") + e.what());
  }
  meshio::writeWholeFile(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace divitor
