#pragma once
// Assembling the instances of one series into a volume: slices sorted along the
// normal by ImagePositionPatient, spacing from positions (never SliceThickness), and
// every inconsistency reported as a named issue by severity.
#include <filesystem>
#include <string>
#include <vector>

#include "core/dicom/generic_header.h"
#include "core/dicom/slice_ordering.h"
#include "core/image/volume.h"

namespace divitor::dicom {

struct SliceSource {
  std::filesystem::path file;
  int frame = 0;
  int slice = 0;  // k in the volume (with filled missing slices, some k have no source)
};

struct AssembledSeries {
  GenericHeader header;              // geometry filled; instances in slice order
  std::vector<SliceSource> slices;   // parallel to header.instances
  std::vector<SeriesIssue> issues;
  std::string source;                // what was assembled, for messages: the files' common folder
  bool ok() const;                   // true when no issue has Severity::Error
  std::string errorSummary() const;  // the Error issues, one per line
};

struct AssembleOptions {
  std::string seriesInstanceUid;  // pick this series when the files hold several; empty: there must be one
  SliceOrderingOptions ordering;
};

// Files to consider: regular files given, and everything under directories given (recursively).
std::vector<std::filesystem::path> collectFiles(const std::vector<std::filesystem::path>& paths);

// Reads headers only (pixel data deferred). Files that are not DICOM are reported as
// a not-dicom warning and skipped; no readable instance at all is an Error issue.
AssembledSeries assembleSeries(const std::vector<std::filesystem::path>& files, const AssembleOptions& options = {});

// Decodes every slice into a Volume (int16 HU), each straight into its place in the one
// allocation (peak memory about the volume plus a slice per thread), on `threads`
// threads. Filled missing slices are interpolated linearly between their neighbours.
// Throws BadInput with the error summary when the series has Error issues, and the
// reader's error when a slice does not decode.
Volume loadVolume(const AssembledSeries& series, int threads = 2);

// A file that starts like DICOM (a Part 10 preamble, or a bare dataset whose first tag is
// in group 0002 or 0008, either byte order): its read errors are errors, not "not DICOM".
bool looksLikeDicom(const std::filesystem::path& file);

}  // namespace divitor::dicom
