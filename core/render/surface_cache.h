#pragma once
// The arches' surfaces of earlier renders, kept so that rendering an exam again after a
// correction (README "Render daemon", Corrections and re-render: new marks, a new tooth
// grid) reuses each surface whose inputs did not change instead of contouring and tiling
// the volume again. An entry is keyed by the SHA-256 of everything the surface depends on:
// the voxels and their geometry, the settings the batch gives the surface, and the build of
// the running program (another build computes the surface afresh). Entries live in
// DIR/<exam>/<role>-<key>.ply (double precision, exact) with <role>-<key>.txt written after
// it (the entry is complete once the .txt exists); a missing, unreadable or mismatched entry
// is a miss, never an error. One exam is rendered by one worker at a time (the job queue),
// so an exam's entries have one writer.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/image/volume.h"
#include "core/mesh/mesh.h"

namespace divitor::render {

struct CachedSurface {
  Mesh mesh;
  double isoValue = 0;
  size_t fallbackSlabs = 0;  // stats.fallbacks + stats.unresolved of the render that made it
};

class SurfaceCache {
 public:
  // dir empty: a cache that finds nothing and stores nothing.
  explicit SurfaceCache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  bool enabled() const { return !dir_.empty(); }

  // The entry of exam's arch `role` for `key`, when complete and readable.
  std::optional<CachedSurface> find(const std::string& exam, const std::string& role, const std::string& key) const;
  // Stores the entry and removes the arch's entries of other keys.
  // @pre exam and role are file-name safe (an exam code, an arch name). @throws Io naming the file.
  void store(const std::string& exam, const std::string& role, const std::string& key, const Mesh& mesh,
             double isoValue, size_t fallbackSlabs) const;

 private:
  std::filesystem::path dir_;
};

// Where an archive keeps its surface cache: ROOT/cache/surfaces.
std::filesystem::path surfaceCacheDir(const std::filesystem::path& archiveRoot);

// SHA-256 of the volume (size, spacing, origin, axes, voxels), `settings` (the caller's
// canonical text of every other input of the surface) and programIdentity().
std::string surfaceKey(const Volume& volume, std::string_view settings);

// The running program's GNU build id ("build-id:<hex>"), or the SHA-256 of its executable
// when it was linked without one: any rebuild changes it.
const std::string& programIdentity();

// Removes the exams' entries not written for maxAge (at daemon start); returns how many
// exam folders it removed. A dir that does not exist holds none.
int removeStaleSurfaces(const std::filesystem::path& dir, std::chrono::seconds maxAge);

}  // namespace divitor::render
