#include "core/phantom/mesh_voxeliser.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <thread>

#include "core/phantom/scanner_noise.h"

namespace divitor::phantom {

namespace {

// The side (+1 left, −1 right, never 0) of p against the directed edge a→b, p moved by
// (ε, ε²): the edge is evaluated in one canonical direction, so the two triangles
// sharing it get exactly opposite answers and a ray through it counts once.
int edgeSide(Vec2 a, Vec2 b, Vec2 p) {
  int flip = 1;
  if (b.x < a.x || (b.x == a.x && b.y < a.y)) {
    std::swap(a, b);
    flip = -1;
  }
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double e = dx * (p.y - a.y) - dy * (p.x - a.x);
  int s = 1;
  if (e > 0) s = 1;
  else if (e < 0) s = -1;
  else if (dy != 0) s = dy > 0 ? -1 : 1;  // e(p') = e + dx·ε² − dy·ε
  return s * flip;
}

int threadCount(int requested) {
  return std::max(1, requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency()));
}

// Rank-1 lattice of n points in the unit square, generator coprime with n near n/φ: every
// projection on an axis is n distinct levels.
std::vector<Vec2> rayOffsets(int n) {
  int g = std::max(1, static_cast<int>(std::lround(n * 0.6180339887)));
  while (std::gcd(g, n) != 1) ++g;
  std::vector<Vec2> o;
  for (int s = 0; s < n; ++s) o.push_back({(s + 0.5) / n - 0.5, ((s * g) % n + 0.5) / n - 0.5});
  return o;
}

// Sorted crossings that balance (every solid entered as often as left, never negative).
bool balanced(const std::vector<ZRayCaster::Crossing>& c) {
  int w = 0;
  for (const auto& x : c) {
    w += x.entering;
    if (w < 0) return false;
  }
  return w == 0;
}

}  // namespace

ZRayCaster::ZRayCaster(const std::vector<const Mesh*>& meshes, Vec2 cellOrigin, double cell, std::array<int, 2> cells)
    : origin_(cellOrigin), cell_(cell), cells_(cells) {
  bins_.resize(static_cast<size_t>(cells[0]) * static_cast<size_t>(cells[1]));
  for (uint32_t s = 0; s < meshes.size(); ++s)
    for (const Triangle& t : meshes[s]->triangles) {
      const Tri tri{meshes[s]->vertices[t[0]], meshes[s]->vertices[t[1]], meshes[s]->vertices[t[2]], s};
      const double lx = std::min({tri.a.x, tri.b.x, tri.c.x}), hx = std::max({tri.a.x, tri.b.x, tri.c.x});
      const double ly = std::min({tri.a.y, tri.b.y, tri.c.y}), hy = std::max({tri.a.y, tri.b.y, tri.c.y});
      const int i0 = std::max(0, static_cast<int>(std::floor((lx - origin_.x) / cell_)));
      const int i1 = std::min(cells_[0] - 1, static_cast<int>(std::floor((hx - origin_.x) / cell_)));
      const int j0 = std::max(0, static_cast<int>(std::floor((ly - origin_.y) / cell_)));
      const int j1 = std::min(cells_[1] - 1, static_cast<int>(std::floor((hy - origin_.y) / cell_)));
      if (i0 > i1 || j0 > j1) continue;
      const auto index = static_cast<uint32_t>(triangles_.size());
      triangles_.push_back(tri);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          bins_[static_cast<size_t>(j) * static_cast<size_t>(cells_[0]) + static_cast<size_t>(i)].push_back(index);
    }
}

void ZRayCaster::cast(double x, double y, std::vector<Crossing>& out) const {
  const double fi = std::floor((x - origin_.x) / cell_), fj = std::floor((y - origin_.y) / cell_);
  if (fi < 0 || fj < 0 || fi >= cells_[0] || fj >= cells_[1]) return;
  const size_t bin = static_cast<size_t>(fj) * static_cast<size_t>(cells_[0]) + static_cast<size_t>(fi);
  const Vec2 p{x, y};
  const size_t first = out.size();
  for (uint32_t index : bins_[bin]) {
    const Tri& t = triangles_[index];
    const Vec2 a{t.a.x, t.a.y}, b{t.b.x, t.b.y}, c{t.c.x, t.c.y};
    const int s = edgeSide(a, b, p);
    if (edgeSide(b, c, p) != s || edgeSide(c, a, p) != s) continue;
    const Vec3 n = cross(t.b - t.a, t.c - t.a);
    double z = n.z != 0 ? t.a.z - (n.x * (x - t.a.x) + n.y * (y - t.a.y)) / n.z : t.a.z;
    z = std::clamp(z, std::min({t.a.z, t.b.z, t.c.z}), std::max({t.a.z, t.b.z, t.c.z}));
    out.push_back({z, -s, t.solid});  // counter-clockwise from above: the normal points up, the ray leaves
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
            [](const Crossing& u, const Crossing& v) { return u.z < v.z; });
}

int ZRayCaster::winding(Vec3 p, uint32_t solid) const {
  std::vector<Crossing> c;
  cast(p.x, p.y, c);
  int w = 0;
  for (const Crossing& x : c)
    if (x.solid == solid && x.z <= p.z) w += x.entering;
  return w;
}

Occupancy meshOccupancy(const AxialGrid& grid, const std::vector<const Mesh*>& meshes, int rays, int threads) {
  const int nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  const double h = grid.pixelSpacing, s = grid.sliceSpacing;
  Occupancy out;
  out.fraction.assign(static_cast<size_t>(nx) * static_cast<size_t>(ny) * static_cast<size_t>(nz), 0.0f);
  const ZRayCaster caster(meshes, {grid.origin.x - h / 2, grid.origin.y - h / 2}, h, {nx, ny});
  const std::vector<Vec2> offsets = rayOffsets(std::clamp(rays, 1, 256));
  const double weight = 1.0 / (static_cast<double>(offsets.size()) * s);
  const double zBottom = grid.origin.z - s / 2;  // lower face of slice 0
  const size_t sliceVoxels = static_cast<size_t>(nx) * static_cast<size_t>(ny);

  std::atomic<int> nextRow{0};
  std::atomic<size_t> unbalanced{0};
  auto work = [&] {
    std::vector<ZRayCaster::Crossing> c;
    for (int j = nextRow++; j < ny; j = nextRow++)
      for (int i = 0; i < nx; ++i) {
        const Vec3 centre = grid.at(i, j, 0);
        for (const Vec2& o : offsets) {
          bool ok = false;
          for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
            c.clear();
            const double jitter = attempt * 1e-6 * h;
            caster.cast(centre.x + o.x * h + 0.37 * jitter, centre.y + o.y * h + 0.61 * jitter, c);
            ok = balanced(c);
          }
          if (!ok) {
            ++unbalanced;
            continue;
          }
          int w = 0;
          for (size_t q = 0; q + 1 < c.size(); ++q) {
            w += c[q].entering;
            if (w <= 0) continue;
            const double z0 = c[q].z, z1 = c[q + 1].z;
            if (z1 <= z0) continue;
            const int k0 = std::max(0, static_cast<int>(std::floor((z0 - zBottom) / s)));
            const int k1 = std::min(nz - 1, static_cast<int>(std::floor((z1 - zBottom) / s)));
            for (int k = k0; k <= k1; ++k) {
              const double lo = std::max(z0, zBottom + k * s), hi = std::min(z1, zBottom + (k + 1) * s);
              if (hi > lo)
                out.fraction[static_cast<size_t>(k) * sliceVoxels + static_cast<size_t>(j) * static_cast<size_t>(nx) +
                             static_cast<size_t>(i)] += static_cast<float>((hi - lo) * weight);
            }
          }
        }
      }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threadCount(threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  out.unbalancedRays = unbalanced;
  return out;
}

void gaussianBlur(std::vector<float>& values, std::array<int, 3> size, std::array<double, 3> sigma) {
  const std::array<size_t, 3> stride{1, static_cast<size_t>(size[0]),
                                     static_cast<size_t>(size[0]) * static_cast<size_t>(size[1])};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(sigma[static_cast<size_t>(axis)] > 0)) continue;
    const double sg = sigma[static_cast<size_t>(axis)];
    const int radius = static_cast<int>(std::ceil(3 * sg));
    std::vector<double> kernel;
    double sum = 0;
    for (int d = -radius; d <= radius; ++d) sum += kernel.emplace_back(std::exp(-0.5 * d * d / (sg * sg)));
    for (double& k : kernel) k /= sum;
    const int n = size[static_cast<size_t>(axis)];
    const size_t st = stride[static_cast<size_t>(axis)];
    std::vector<float> line(static_cast<size_t>(n));
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;  // the two other axes
    for (int v = 0; v < size[static_cast<size_t>(a2)]; ++v)
      for (int u = 0; u < size[static_cast<size_t>(a1)]; ++u) {
        const size_t base = static_cast<size_t>(u) * stride[static_cast<size_t>(a1)] +
                            static_cast<size_t>(v) * stride[static_cast<size_t>(a2)];
        for (int q = 0; q < n; ++q) line[static_cast<size_t>(q)] = values[base + static_cast<size_t>(q) * st];
        for (int q = 0; q < n; ++q) {
          double acc = 0;
          for (int d = -radius; d <= radius; ++d)
            acc += kernel[static_cast<size_t>(d + radius)] * line[static_cast<size_t>(std::clamp(q + d, 0, n - 1))];
          values[base + static_cast<size_t>(q) * st] = static_cast<float>(acc);
        }
      }
  }
}

Volume voxeliseMeshes(const AxialGrid& grid, const std::vector<const Mesh*>& meshes, const MeshVoxeliseOptions& options,
                      size_t* unbalancedRays) {
  Occupancy occ = meshOccupancy(grid, meshes, options.rays, options.threads);
  if (unbalancedRays) *unbalancedRays = occ.unbalancedRays;
  if (options.blurSigma > 0)
    gaussianBlur(occ.fraction, grid.size,
                 {options.blurSigma / grid.pixelSpacing, options.blurSigma / grid.pixelSpacing,
                  options.blurSigma / grid.sliceSpacing});
  Volume v;
  v.size = grid.size;
  v.spacing = {grid.pixelSpacing, grid.pixelSpacing, grid.sliceSpacing};
  v.origin = grid.origin;
  v.hu.assign(v.voxelCount(), 0);
  const double air = options.hu.air, span = options.hu.plaster - options.hu.air;
  std::vector<float> slice(v.sliceVoxels());
  for (int k = 0; k < grid.size[2]; ++k) {
    const float* f = occ.fraction.data() + static_cast<size_t>(k) * v.sliceVoxels();
    for (size_t i = 0; i < slice.size(); ++i) slice[i] = static_cast<float>(air + span * f[i]);
    addScannerNoise(slice, options.noiseSigma, options.seed, options.noiseLabel, k);
    int16_t* out = v.slice(k);
    for (size_t i = 0; i < slice.size(); ++i)
      out[i] = static_cast<int16_t>(std::clamp(std::lround(slice[i]), static_cast<long>(options.lowest),
                                               static_cast<long>(options.highest)));
  }
  return v;
}

}  // namespace divitor::phantom
