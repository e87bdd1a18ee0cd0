#pragma once
// The costly outputs of earlier renders, kept so that rendering an exam again after a
// correction (docs/render-daemon.md, Corrections and re-render: new marks, a new tooth grid,
// another threshold) reuses each stage output whose inputs did not change instead of
// computing it again: an arch's surface (contours and tiling) and an arch's teeth (the
// grid's segmentation and the tooth meshes). An entry is keyed by the SHA-256 of everything
// the stage depends on: the arch's voxels and their geometry, the settings the batch gives
// the stage, the stage's name and the build of the running program (another build computes
// afresh). Entries live in DIR/<exam>/<entry>-<key>.ply (the mesh, double precision, exact,
// with its labels) with <entry>-<key>.txt, the stage's record, written after it (the entry
// is complete once the .txt exists); a missing, unreadable or mismatched entry is a miss,
// never an error. One exam is rendered by one worker at a time (the job queue), so an
// exam's entries have one writer.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/image/volume.h"
#include "core/mesh/mesh.h"

namespace divitor::render {

// A stage's cached output: its mesh and the text the stage wrote about it.
struct CacheEntry {
  Mesh mesh;
  std::string record;
};

class StageCache {
 public:
  // dir empty: a cache that finds nothing and stores nothing.
  explicit StageCache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  bool enabled() const { return !dir_.empty(); }

  // The entry `entry` (e.g. "maxillary-surface") of exam for `key`, when complete and readable.
  std::optional<CacheEntry> find(const std::string& exam, const std::string& entry, const std::string& key) const;
  // Stores the entry and removes the exam's entries of that name with other keys.
  // @pre exam and entry are file-name safe (an exam code; an arch name and a stage) and
  //      entry is not a prefix of another entry name followed by '-'. @throws Io naming the file.
  void store(const std::string& exam, const std::string& entry, const std::string& key, const Mesh& mesh,
             std::string_view record) const;

 private:
  std::filesystem::path dir_;
};

// Where an archive keeps its stage cache: ROOT/cache/surfaces (arch and tooth surfaces).
std::filesystem::path stageCacheDir(const std::filesystem::path& archiveRoot);

// SHA-256 (hex) of a volume's size, spacing, origin, axes and voxels: computed once per arch
// and shared by the keys of its stages.
std::string volumeDigest(const Volume& volume);

// The key of `stage`'s output: SHA-256 of programIdentity(), the stage's name, `settings`
// (the caller's canonical text of every other input of the stage) and the volume's digest.
std::string stageKey(std::string_view volumeDigest, std::string_view stage, std::string_view settings);

// The running program's GNU build id ("build-id:<hex>"), or the SHA-256 of its executable
// when it was linked without one: any rebuild changes it.
const std::string& programIdentity();

// Removes the exams' entries not written for maxAge (at daemon start); returns how many
// exam folders it removed. A dir that does not exist holds none.
int removeStaleEntries(const std::filesystem::path& dir, std::chrono::seconds maxAge);

// An arch's surface as the surface stage keeps it (entry "<role>-surface").
struct CachedSurface {
  Mesh mesh;
  double isoValue = 0;
  size_t fallbackSlabs = 0;  // stats.fallbacks + stats.unresolved of the render that made it
};
std::optional<CachedSurface> findSurface(const StageCache& cache, const std::string& exam, const std::string& role,
                                         const std::string& key);
void storeSurface(const StageCache& cache, const std::string& exam, const std::string& role, const std::string& key,
                  const CachedSurface& surface);

}  // namespace divitor::render
