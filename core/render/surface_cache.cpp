#include "core/render/surface_cache.h"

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

constexpr const char* kEntryHeader = "divitor-surface-cache 1";

fs::path meshFile(const fs::path& dir, const std::string& exam, const std::string& role, const std::string& key) {
  return dir / exam / (role + "-" + key + ".ply");
}
fs::path recordFile(const fs::path& dir, const std::string& exam, const std::string& role, const std::string& key) {
  return dir / exam / (role + "-" + key + ".txt");
}

std::string recordText(const std::string& key, double isoValue, size_t fallbackSlabs, size_t triangles) {
  char iso[64];
  std::snprintf(iso, sizeof iso, "%.17g", isoValue);
  std::ostringstream out;
  out << kEntryHeader << "\nkey " << key << "\niso " << iso << "\nfallback-slabs " << fallbackSlabs << "\ntriangles "
      << triangles << "\n";
  return out.str();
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

fs::path surfaceCacheDir(const fs::path& archiveRoot) { return archiveRoot / "cache" / "surfaces"; }

const std::string& programIdentity() {
  static const std::string identity = [] {
    const std::string id = gnuBuildId();
    return id.empty() ? "exe-sha256:" + archive::sha256FileHex("/proc/self/exe") : "build-id:" + id;
  }();
  return identity;
}

std::string surfaceKey(const Volume& volume, std::string_view settings) {
  archive::Sha256 h;
  const std::string program = programIdentity();
  h.update(program);
  h.update("\n");
  h.update(settings);
  h.update("\n");
  h.update(volume.size.data(), sizeof(volume.size));
  for (const Vec3& v : {volume.spacing, volume.origin, volume.axes[0], volume.axes[1], volume.axes[2]}) {
    const double xyz[3] = {v.x, v.y, v.z};
    h.update(xyz, sizeof xyz);
  }
  h.update(volume.hu.data(), volume.hu.size() * sizeof(int16_t));
  return h.hexDigest();
}

std::optional<CachedSurface> SurfaceCache::find(const std::string& exam, const std::string& role,
                                                const std::string& key) const {
  if (!enabled()) return std::nullopt;
  std::ifstream in(recordFile(dir_, exam, role, key));
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  std::string header, name, storedKey;
  std::getline(text, header);
  CachedSurface s;
  size_t triangles = 0;
  if (header != kEntryHeader) return std::nullopt;
  if (!(text >> name >> storedKey) || name != "key" || storedKey != key) return std::nullopt;
  if (!(text >> name >> s.isoValue) || name != "iso") return std::nullopt;
  if (!(text >> name >> s.fallbackSlabs) || name != "fallback-slabs") return std::nullopt;
  if (!(text >> name >> triangles) || name != "triangles") return std::nullopt;
  try {
    s.mesh = readPly(meshFile(dir_, exam, role, key)).mesh;
  } catch (const Error&) {
    return std::nullopt;  // damaged: computed again and stored afresh
  }
  if (s.mesh.triangles.size() != triangles) return std::nullopt;
  s.mesh.labels.clear();
  return s;
}

void SurfaceCache::store(const std::string& exam, const std::string& role, const std::string& key, const Mesh& mesh,
                         double isoValue, size_t fallbackSlabs) const {
  if (!enabled()) return;
  const fs::path folder = dir_ / exam;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throwIo(folder.string(), "cannot create the surface cache folder: " + ec.message());
  PlyWriteOptions po;
  po.doublePrecision = true;  // the very vertices: a reused surface gives the same files
  writePly(mesh, meshFile(dir_, exam, role, key), po);
  batch::writeFileAtomically(recordFile(dir_, exam, role, key),
                             recordText(key, isoValue, fallbackSlabs, mesh.triangles.size()));
  // The arch's entries of other keys are stale now.
  const std::string prefix = role + "-";
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.find(key) != std::string::npos) continue;
    fs::remove(e.path(), ec);
  }
}

int removeStaleSurfaces(const fs::path& dir, std::chrono::seconds maxAge) {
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
