#pragma once
// A PNG preview of a volume: one axial slice (the middle one by default), 8-bit grey
// through a display window, rows top to bottom as the scanner displays them.
#include <filesystem>

#include "core/image/volume.h"

namespace divitor {

struct DisplayWindow {
  double center = 0, width = 1;  // HU; width > 0
};

// Plaster (about 1000–2000 HU) and air: -1000..2000 HU from black to white, so that the
// cast, its trapped air bubbles and metal needles (saturated white) all show.
inline constexpr DisplayWindow kPlasterWindow{500, 3000};

// Grey level of one HU value: linear over [center - width/2, center + width/2], clamped.
uint8_t windowed(int16_t hu, const DisplayWindow& window);

// Writes slice k (default: size[2] / 2) as an 8-bit grey PNG. Throws Usage for an empty
// volume, a k outside it or a window width ≤ 0, Io when the file cannot be written.
void writePngPreview(const Volume& volume, const std::filesystem::path& path, const DisplayWindow& window = kPlasterWindow,
                     int k = -1);

}  // namespace divitor
