#include "core/phantom/voxeliser.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "core/phantom/metal_streaks.h"
#include "core/phantom/scanner_noise.h"

namespace divitor::phantom {

namespace {

constexpr int kTile = 8;
constexpr int kSamples = 64;

// Sample offsets in the unit voxel: a rank-1 lattice (generator 1, 19, 27 mod 64) whose
// projections on each axis are all distinct, so a surface parallel to a grid plane still
// gets 64 levels of partial volume.
std::array<Vec3, kSamples> sampleOffsets() {
  std::array<Vec3, kSamples> o{};
  for (int s = 0; s < kSamples; ++s)
    o[static_cast<size_t>(s)] = {(s + 0.5) / kSamples - 0.5, ((s * 19) % kSamples + 0.5) / kSamples - 0.5,
                                 ((s * 27) % kSamples + 0.5) / kSamples - 0.5};
  return o;
}

struct CastIndex {
  const CastModel* cast = nullptr;
  RigidTransform toCast;  // patient → occlusal frame of the cast
  Box3 bounds;
  std::vector<Solid> metal;  // the needle first, then other metal parts
};

// The solids of one cast that can matter inside one tile.
struct ActiveCast {
  const CastIndex* index = nullptr;
  std::vector<const Solid*> plaster;
  bool full = false;  // the tile lies wholly inside some plaster solid
  std::vector<const Sphere*> bubbles;
  std::vector<const Solid*> metal;  // the needle and other metal parts near the tile
};

Material sampleMaterial(const ActiveCast& a, Vec3 p) {
  for (const Solid* m : a.metal)
    if (bound(*m, p) < 0) return Material::Metal;
  bool inPlaster = a.full;
  for (size_t i = 0; !inPlaster && i < a.plaster.size(); ++i) inPlaster = bound(*a.plaster[i], p) < 0;
  if (!inPlaster) return Material::Air;
  for (const Sphere* b : a.bubbles)
    if (bound(*b, p) < 0) return Material::Air;
  return Material::Plaster;
}

// The material of the whole ball of radius r around p, or nullopt when it is mixed.
std::optional<Material> uniformMaterial(const ActiveCast& a, Vec3 p, double r) {
  for (const Solid* m : a.metal) {
    const double dMetal = bound(*m, p);
    if (std::fabs(dMetal) <= r) return std::nullopt;
    if (dMetal < 0) return Material::Metal;
  }
  double dPlaster = a.full ? -INFINITY : INFINITY;
  for (const Solid* s : a.plaster) dPlaster = std::min(dPlaster, bound(*s, p));
  double dBubble = INFINITY;
  for (const Sphere* b : a.bubbles) dBubble = std::min(dBubble, bound(*b, p));
  const double g = std::max(dPlaster, -dBubble);  // plaster minus bubbles
  if (std::fabs(g) <= r) return std::nullopt;
  return g < 0 ? Material::Plaster : Material::Air;
}

class SliceVoxeliser {
 public:
  SliceVoxeliser(const VoxelGrid& grid, const std::vector<CastIndex>& casts, const VoxeliseOptions& options)
      : grid_(grid), casts_(casts), options_(options), offsets_(sampleOffsets()) {}

  void run(int k, float* out) {
    const int nx = grid_.size[0], ny = grid_.size[1];
    const double h = grid_.spacing;
    const double dz = grid_.dz();
    const double tileRadius = std::sqrt(2.0 * kTile * kTile * h * h + dz * dz) / 2;
    const double voxelRadius = std::sqrt(2 * h * h + dz * dz) / 2;
    for (int tj = 0; tj < ny; tj += kTile)
      for (int ti = 0; ti < nx; ti += kTile) {
        const int ei = std::min(ti + kTile, nx), ej = std::min(tj + kTile, ny);
        const Vec3 centre = grid_.at((ti + ei - 1) / 2.0, (tj + ej - 1) / 2.0, k);
        collectActive(centre, tileRadius);
        std::optional<Material> tileMaterial;
        if (active_.empty()) tileMaterial = Material::Air;
        else if (active_.size() == 1) tileMaterial = uniformMaterial(active_[0], active_[0].index->toCast.apply(centre), tileRadius);
        for (int j = tj; j < ej; ++j)
          for (int i = ti; i < ei; ++i)
            out[static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i)] =
                static_cast<float>(tileMaterial ? hu(*tileMaterial) : voxelValue(grid_.at(i, j, k), voxelRadius));
      }
  }

 private:
  double hu(Material m) const {
    return m == Material::Metal ? options_.hu.metal : (m == Material::Plaster ? options_.hu.plaster : options_.hu.air);
  }

  void collectActive(Vec3 centre, double radius) {
    active_.clear();
    for (const CastIndex& ci : casts_) {
      const Vec3 p = ci.toCast.apply(centre);
      if (!ci.bounds.contains(p, radius)) continue;
      ActiveCast a;
      a.index = &ci;
      const CastModel& c = *ci.cast;
      for (const Solid& s : c.plaster) {
        const double d = bound(s, p);
        if (d < -radius) a.full = true;
        if (d < radius) a.plaster.push_back(&s);
      }
      if (a.full) a.plaster.clear();
      for (const Solid& m : ci.metal)
        if (bound(m, p) < radius) a.metal.push_back(&m);
      if (!a.full && a.plaster.empty() && a.metal.empty()) continue;
      for (const Sphere& b : c.bubbles)
        if (bound(b, p) < radius) a.bubbles.push_back(&b);
      active_.push_back(std::move(a));
    }
  }

  double voxelValue(Vec3 centre, double voxelRadius) {
    // Casts never overlap, but a voxel may see two: the densest material wins per sample.
    bool mixed = false;
    Material whole = Material::Air;
    for (const ActiveCast& a : active_) {
      const auto m = uniformMaterial(a, a.index->toCast.apply(centre), voxelRadius);
      if (!m) mixed = true;
      else whole = std::max(whole, *m);
    }
    if (!mixed) return hu(whole);
    double sum = 0;
    for (const Vec3& o : offsets_) {
      const Vec3 q = centre + Vec3{o.x * grid_.spacing, o.y * grid_.spacing, o.z * grid_.dz()};
      Material m = Material::Air;
      for (const ActiveCast& a : active_) m = std::max(m, sampleMaterial(a, a.index->toCast.apply(q)));
      sum += hu(m);
    }
    return sum / kSamples;
  }

  const VoxelGrid& grid_;
  const std::vector<CastIndex>& casts_;
  const VoxeliseOptions& options_;
  const std::array<Vec3, kSamples> offsets_;
  std::vector<ActiveCast> active_;
};

}  // namespace

Volume voxelise(const VoxelGrid& grid, const std::vector<PlacedCast>& casts, const VoxeliseOptions& options) {
  Volume v;
  v.size = grid.size;
  v.spacing = {grid.spacing, grid.spacing, grid.dz()};
  v.origin = grid.origin;
  v.hu.assign(v.voxelCount(), 0);

  std::vector<CastIndex> index;
  for (const PlacedCast& pc : casts) {
    std::vector<Solid> metal{Solid{pc.cast.mark.needle}};
    metal.insert(metal.end(), pc.cast.otherMetal.begin(), pc.cast.otherMetal.end());
    index.push_back({&pc.cast, pc.toPatient.inverse(), pc.cast.bounds(), std::move(metal)});
  }

  const int threads = std::max(1, options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<int> next{0};
  auto work = [&] {
    SliceVoxeliser slicer(grid, index, options);
    std::vector<float> slice(v.sliceVoxels());
    for (int k = next++; k < grid.size[2]; k = next++) {
      slicer.run(k, slice.data());
      addMetalStreaks(slice, grid, metalStreakLines(grid, k, casts, options.seed));
      addScannerNoise(slice, options.noiseSigma, options.seed, options.noiseLabel, k);
      int16_t* out = v.slice(k);
      for (size_t i = 0; i < slice.size(); ++i)
        out[i] = static_cast<int16_t>(std::clamp(std::lround(slice[i]), static_cast<long>(options.lowest),
                                                 static_cast<long>(options.highest)));
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return v;
}

}  // namespace divitor::phantom
