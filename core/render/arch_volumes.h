#pragma once
// The volumes of an exam's arches: each batch series assembled and loaded; a series
// holding both casts is split at the air gap between them.
#include <filesystem>
#include <string>
#include <vector>

#include "core/batch/render_batch.h"
#include "core/image/volume.h"

namespace divitor::render {

struct ArchVolume {
  batch::Arch arch = batch::Arch::Maxillary;  // never Both
  Volume volume;
  std::filesystem::path seriesDirectory;
  int firstSlice = 0;  // its first slice in the series' volume (> 0 for the upper part of a both-jaws series)
};

// A series folder of the batch, resolved against the archive root when relative.
std::filesystem::path resolveSeriesDirectory(const batch::BatchSeries& series, const std::filesystem::path& archiveRoot);

// Slices [first, last] of a volume as a volume of their own (origin moved along k).
// @pre 0 <= first <= last < volume.size[2]
Volume sliceRange(const Volume& volume, int first, int last);

// The arch volumes of one batch series: one, or two for a "both" series (split at the air
// gap between the casts).
// @throws BadInput naming the series folder when it cannot be assembled, its instance
//         count differs from the batch's, or a "both" series has no air gap.
std::vector<ArchVolume> loadSeriesVolumes(const batch::BatchSeries& series, const std::filesystem::path& archiveRoot,
                                          int threads);

// Every series of the batch (loadSeriesVolumes), maxillary first.
// @throws as loadSeriesVolumes; BadInput when two series give one arch.
std::vector<ArchVolume> loadArchVolumes(const batch::RenderBatch& batch, const std::filesystem::path& archiveRoot,
                                        int threads);

}  // namespace divitor::render
