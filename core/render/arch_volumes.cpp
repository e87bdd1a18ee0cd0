#include "core/render/arch_volumes.h"

#include <algorithm>

#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/image/volume_crop.h"
#include "core/ingest/air_gap.h"

namespace divitor::render {

namespace fs = std::filesystem;

fs::path resolveSeriesDirectory(const batch::BatchSeries& series, const fs::path& archiveRoot) {
  const fs::path dir = series.directory;
  return dir.is_absolute() ? dir : archiveRoot / dir;
}

Volume sliceRange(const Volume& volume, int first, int last) {
  VoxelBox box;
  box.lo = {0, 0, first};
  box.hi = {volume.size[0] - 1, volume.size[1] - 1, last};
  return cropVolume(volume, box);
}

namespace {

Volume loadSeries(const batch::BatchSeries& series, const fs::path& dir, int threads) {
  dicom::AssembleOptions options;
  options.seriesInstanceUid = series.seriesUid;
  const auto assembled = dicom::assembleSeries(dicom::collectFiles({dir}), options);
  if (!assembled.ok()) throwBadInput(dir.string(), "series " + series.seriesUid + " cannot be assembled:\n" + assembled.errorSummary());
  if (series.instances && static_cast<int>(assembled.slices.size()) != *series.instances)
    throwBadInput(dir.string(), "series " + series.seriesUid + " has " + std::to_string(assembled.slices.size()) +
                                    " slices, the batch file expects " + std::to_string(*series.instances));
  return dicom::loadVolume(assembled, std::max(1, threads));
}

}  // namespace

std::vector<ArchVolume> loadSeriesVolumes(const batch::BatchSeries& series, const fs::path& archiveRoot, int threads) {
  const fs::path dir = resolveSeriesDirectory(series, archiveRoot);
  Volume volume = loadSeries(series, dir, threads);
  std::vector<ArchVolume> out;
  if (series.role != batch::Arch::Both) {
    out.push_back({series.role, std::move(volume), dir, 0});
    return out;
  }
  const auto gap = ingest::findAirGap(volume);
  if (!gap) throwBadInput(dir.string(), "series " + series.seriesUid + " is marked 'both' but has no air gap between two casts");
  Volume low = sliceRange(volume, 0, gap->splitSlice - 1);
  Volume high = sliceRange(volume, gap->splitSlice, volume.size[2] - 1);
  volume = Volume{};
  const auto lowArch = gap->lowSideIsMandible ? batch::Arch::Mandible : batch::Arch::Maxillary;
  const auto highArch = gap->lowSideIsMandible ? batch::Arch::Maxillary : batch::Arch::Mandible;
  out.push_back({lowArch, std::move(low), dir, 0});
  out.push_back({highArch, std::move(high), dir, gap->splitSlice});
  return out;
}

std::vector<ArchVolume> loadArchVolumes(const batch::RenderBatch& batch, const fs::path& archiveRoot, int threads) {
  std::vector<ArchVolume> out;
  for (const auto& series : batch.series)
    for (ArchVolume& av : loadSeriesVolumes(series, archiveRoot, threads)) out.push_back(std::move(av));
  std::sort(out.begin(), out.end(), [](const ArchVolume& a, const ArchVolume& b) { return a.arch < b.arch; });
  for (size_t i = 1; i < out.size(); ++i)
    if (out[i].arch == out[i - 1].arch)
      throwBadInput(out[i].seriesDirectory.string(), std::string("two series give the ") + batch::archName(out[i].arch) + " arch");
  return out;
}

}  // namespace divitor::render
