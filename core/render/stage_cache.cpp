#include "core/render/stage_cache.h"

#include <elf.h>
#include <link.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/archive/sha256.h"
#include "core/batch/atomic_file.h"
#include "core/error/error.h"
#include "core/mesh/ply.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kEntryHeader = "divitor-stage-cache 2";

fs::path meshFile(const fs::path& dir, const std::string& exam, const std::string& entry, const std::string& key) {
  return dir / exam / (entry + "-" + key + ".ply");
}
fs::path recordFile(const fs::path& dir, const std::string& exam, const std::string& entry, const std::string& key) {
  return dir / exam / (entry + "-" + key + ".txt");
}

// The line "NAME VALUE" at `at` of `text`, moving `at` past it; nullopt when it is not there.
std::optional<std::string> field(std::string_view text, size_t& at, std::string_view name) {
  const size_t end = text.find('\n', at);
  if (end == std::string_view::npos) return std::nullopt;
  const std::string_view line = text.substr(at, end - at);
  if (line.size() <= name.size() || line.substr(0, name.size()) != name || line[name.size()] != ' ') return std::nullopt;
  at = end + 1;
  return std::string(line.substr(name.size() + 1));
}

// The GNU build id note of the main program (the first object dl_iterate_phdr reports).
std::string gnuBuildId() {
  std::string hex;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) -> int {
        auto& out = *static_cast<std::string*>(data);
        for (int i = 0; i < info->dlpi_phnum && out.empty(); ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_NOTE) continue;
          const char* p = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
          const char* end = p + ph.p_memsz;
          while (p + sizeof(ElfW(Nhdr)) <= end) {
            const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
            const char* name = p + sizeof(ElfW(Nhdr));
            const char* desc = name + ((note->n_namesz + 3u) & ~3u);
            const char* next = desc + ((note->n_descsz + 3u) & ~3u);
            if (next > end) break;
            if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0) {
              static const char* digits = "0123456789abcdef";
              for (unsigned j = 0; j < note->n_descsz; ++j) {
                const auto byte = static_cast<unsigned char>(desc[j]);
                out += digits[byte >> 4];
                out += digits[byte & 15];
              }
              break;
            }
            p = next;
          }
        }
        return 1;  // the main program only
      },
      &hex);
  return hex;
}

}  // namespace

fs::path stageCacheDir(const fs::path& archiveRoot) { return archiveRoot / "cache" / "surfaces"; }

const std::string& programIdentity() {
  static const std::string identity = [] {
    const std::string id = gnuBuildId();
    return id.empty() ? "exe-sha256:" + archive::sha256FileHex("/proc/self/exe") : "build-id:" + id;
  }();
  return identity;
}

std::string volumeDigest(const Volume& volume) {
  archive::Sha256 h;
  h.update(volume.size.data(), sizeof(volume.size));
  for (const Vec3& v : {volume.spacing, volume.origin, volume.axes[0], volume.axes[1], volume.axes[2]}) {
    const double xyz[3] = {v.x, v.y, v.z};
    h.update(xyz, sizeof xyz);
  }
  h.update(volume.hu.data(), volume.hu.size() * sizeof(int16_t));
  return h.hexDigest();
}

std::string stageKey(std::string_view volumeDigest, std::string_view stage, std::string_view settings) {
  archive::Sha256 h;
  // Each part prefixed by its length: no two different lists of parts hash the same bytes.
  for (const std::string_view part : {std::string_view(programIdentity()), stage, volumeDigest, settings}) {
    h.update(std::to_string(part.size()) + ":");
    h.update(part);
  }
  return h.hexDigest();
}

std::optional<CacheEntry> StageCache::find(const std::string& exam, const std::string& entry,
                                           const std::string& key) const {
  if (!enabled()) return std::nullopt;
  std::ifstream in(recordFile(dir_, exam, entry, key), std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream stream;
  stream << in.rdbuf();
  const std::string text = stream.str();
  size_t at = 0;
  if (text.compare(0, kEntryHeader.size(), kEntryHeader) != 0 || text.size() <= kEntryHeader.size() ||
      text[kEntryHeader.size()] != '\n')
    return std::nullopt;
  at = kEntryHeader.size() + 1;
  const auto storedKey = field(text, at, "key");
  const auto triangles = field(text, at, "triangles");
  const auto vertices = field(text, at, "vertices");
  if (!storedKey || *storedKey != key || !triangles || !vertices) return std::nullopt;
  CacheEntry e;
  try {
    e.mesh = readPly(meshFile(dir_, exam, entry, key)).mesh;
  } catch (const Error&) {
    return std::nullopt;  // damaged: computed again and stored afresh
  }
  if (std::to_string(e.mesh.triangles.size()) != *triangles || std::to_string(e.mesh.vertices.size()) != *vertices)
    return std::nullopt;
  e.record = text.substr(at);
  return e;
}

void StageCache::store(const std::string& exam, const std::string& entry, const std::string& key, const Mesh& mesh,
                       std::string_view record) const {
  if (!enabled()) return;
  const fs::path folder = dir_ / exam;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throwIo(folder.string(), "cannot create the stage cache folder: " + ec.message());
  PlyWriteOptions po;
  po.doublePrecision = true;  // the very vertices: a reused output gives the same files
  writePly(mesh, meshFile(dir_, exam, entry, key), po);
  std::string text(kEntryHeader);
  text += "\nkey " + key + "\ntriangles " + std::to_string(mesh.triangles.size()) + "\nvertices " +
          std::to_string(mesh.vertices.size()) + "\n";
  text += record;
  batch::writeFileAtomically(recordFile(dir_, exam, entry, key), text);
  // The entry's files of other keys are stale now.
  const std::string prefix = entry + "-";
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.find(key) != std::string::npos) continue;
    fs::remove(e.path(), ec);
  }
}

std::optional<CachedSurface> findSurface(const StageCache& cache, const std::string& exam, const std::string& role,
                                         const std::string& key) {
  auto e = cache.find(exam, role + "-surface", key);
  if (!e) return std::nullopt;
  std::istringstream record(e->record);
  std::string name;
  CachedSurface s;
  if (!(record >> name >> s.isoValue) || name != "iso") return std::nullopt;
  if (!(record >> name >> s.fallbackSlabs) || name != "fallback-slabs") return std::nullopt;
  s.mesh = std::move(e->mesh);
  s.mesh.labels.clear();
  return s;
}

void storeSurface(const StageCache& cache, const std::string& exam, const std::string& role, const std::string& key,
                  const CachedSurface& surface) {
  char iso[64];
  std::snprintf(iso, sizeof iso, "%.17g", surface.isoValue);
  cache.store(exam, role + "-surface", key, surface.mesh,
              std::string("iso ") + iso + "\nfallback-slabs " + std::to_string(surface.fallbackSlabs) + "\n");
}

int removeStaleEntries(const fs::path& dir, std::chrono::seconds maxAge) {
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return 0;
  const auto now = fs::file_time_type::clock::now();
  int removed = 0;
  for (const auto& exam : fs::directory_iterator(dir, ec)) {
    if (!exam.is_directory(ec)) continue;
    auto newest = fs::file_time_type::min();
    for (const auto& f : fs::directory_iterator(exam.path(), ec)) newest = std::max(newest, f.last_write_time(ec));
    if (now - newest <= maxAge) continue;
    fs::remove_all(exam.path(), ec);
    if (!ec) ++removed;
  }
  return removed;
}

}  // namespace divitor::render
