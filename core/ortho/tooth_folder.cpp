#include "core/ortho/tooth_folder.h"

#include <algorithm>
#include <map>

#include "core/error/error.h"
#include "core/mesh/mesh_file.h"
#include "core/ortho/measurements.h"

namespace divitor::ortho {

namespace {

bool isMeshExtension(const std::string& ext) { return ext == ".stl" || ext == ".ply" || ext == ".obj"; }
bool upperTooth(int fdi) { return fdi / 10 == 1 || fdi / 10 == 2; }

}  // namespace

std::optional<int> toothFileNumber(const std::string& name) {
  const std::filesystem::path p(name);
  const std::string stem = p.stem().string();
  if (!isMeshExtension(p.extension().string()) || stem.size() != 8 || stem.rfind("tooth-", 0) != 0) return std::nullopt;
  if (stem[6] < '0' || stem[6] > '9' || stem[7] < '0' || stem[7] > '9') return std::nullopt;
  return (stem[6] - '0') * 10 + (stem[7] - '0');
}

ToothFolder readToothFolder(const std::filesystem::path& dir, std::optional<batch::Arch> arch) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throwBadInput(dir.string(), "no such folder (a folder of tooth-<FDI>.stl files)");
  std::map<int, std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    if (name.rfind("tooth-", 0) != 0 || !isMeshExtension(ext)) continue;
    const std::optional<int> fdi = toothFileNumber(name);
    const int q = fdi ? *fdi / 10 : 0, pos = fdi ? *fdi % 10 : 0;
    if (!fdi || q < 1 || q > 4 || pos < 1 || pos > 8)
      throwBadInput(entry.path().string(), "file name is not tooth-<FDI>" + ext +
                                               " with a permanent tooth's FDI number (11-18, 21-28, 31-38, 41-48)");
    if (auto [it, fresh] = files.emplace(*fdi, entry.path()); !fresh)
      throwBadInput(entry.path().string(), "tooth " + std::to_string(*fdi) + " twice (also " + it->second.filename().string() + ")");
  }
  if (ec) throwIo(dir.string(), "cannot list the folder: " + ec.message());
  if (files.empty()) throwBadInput(dir.string(), "no tooth-<FDI>.stl files in the folder");

  ToothFolder out;
  if (arch) {
    out.arch = *arch;
  } else {
    const bool upper = upperTooth(files.begin()->first);
    for (const auto& [fdi, path] : files)
      if (upperTooth(fdi) != upper)
        throwBadInput(dir.string(), "holds maxillary and mandibular teeth (" + files.begin()->second.filename().string() +
                                        ", " + path.filename().string() + "): one folder per arch");
    out.arch = upper ? batch::Arch::Maxillary : batch::Arch::Mandible;
  }
  for (const auto& [fdi, path] : files) {
    if (upperTooth(fdi) != (out.arch == batch::Arch::Maxillary))
      throwBadInput(path.string(), "tooth " + std::to_string(fdi) + " is a " + (upperTooth(fdi) ? "maxillary" : "mandibular") +
                                       " tooth, but the folder is the " + batch::archName(out.arch) + "'s");
    ToothMesh t{fdi, readMeshFile(path)};
    checkToothMesh(t, out.arch, path.string());
    out.teeth.push_back(std::move(t));
  }
  return out;
}

}  // namespace divitor::ortho
