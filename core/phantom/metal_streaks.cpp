#include "core/phantom/metal_streaks.h"

#include <cmath>
#include <numbers>

#include "core/phantom/random_stream.h"

namespace divitor::phantom {

namespace {

struct Section {
  Vec2 centre;
  double radius;
  uint64_t stream;  // which metal part: its lines' angles are drawn once for all slices
};

}  // namespace

std::vector<StreakLine> metalStreakLines(const VoxelGrid& grid, int k, const std::vector<PlacedCast>& casts, uint64_t seed) {
  std::vector<Section> sections;
  double amplitude = 0;
  int count = 0;
  const double z = grid.at(0, 0, k).z;
  for (size_t c = 0; c < casts.size(); ++c) {
    const CastModel& cast = casts[c].cast;
    if (cast.variation.metalStreakHu <= 0) continue;
    amplitude = cast.variation.metalStreakHu;
    count = cast.variation.metalStreakCount;
    std::vector<const Cylinder*> metal{&cast.mark.needle};
    for (const Solid& s : cast.otherMetal)
      if (const auto* cyl = std::get_if<Cylinder>(&s)) metal.push_back(cyl);
    for (size_t m = 0; m < metal.size(); ++m) {
      // Where the part's axis crosses the slice's plane, in patient coordinates.
      const Vec3 a = casts[c].toPatient.apply(metal[m]->base), b = casts[c].toPatient.apply(metal[m]->end());
      if (std::fabs(b.z - a.z) < 1e-9 || (z - a.z) * (z - b.z) > 0) continue;
      const double t = (z - a.z) / (b.z - a.z);
      sections.push_back({{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, metal[m]->radius, c * 16 + m});
    }
  }
  std::vector<StreakLine> lines;
  for (const Section& s : sections) {
    RandomStream angles(seed, "metal-streaks", s.stream);
    for (int j = 0; j < count; ++j) {
      const double theta = angles.uniform(0, std::numbers::pi);
      lines.push_back({s.centre, {std::cos(theta), std::sin(theta)}, j % 2 == 0 ? amplitude : -amplitude, s.radius});
    }
  }
  for (size_t i = 0; i < sections.size(); ++i)
    for (size_t j = i + 1; j < sections.size(); ++j) {
      const Vec2 d = sections[j].centre - sections[i].centre;
      if (norm(d) < 1e-6) continue;
      lines.push_back({sections[i].centre, d * (1.0 / norm(d)), -amplitude, std::min(sections[i].radius, sections[j].radius)});
    }
  return lines;
}

void addMetalStreaks(std::span<float> slice, const VoxelGrid& grid, const std::vector<StreakLine>& lines) {
  const int nx = grid.size[0], ny = grid.size[1];
  for (const StreakLine& l : lines) {
    const Vec2 normal{-l.direction.y, l.direction.x};
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 p = grid.at(i, j, 0);
        const double s = dot(Vec2{p.x, p.y} - l.point, normal) / l.width;
        if (std::fabs(s) > 4) continue;
        // The ramp filter's response to a thin line: (1 − 2 s²) e^(−s²), zero mean across it.
        slice[static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i)] +=
            static_cast<float>(l.amplitude * (1 - 2 * s * s) * std::exp(-s * s));
      }
  }
}

}  // namespace divitor::phantom
