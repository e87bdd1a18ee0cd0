#pragma once
// Assembling the instances of one series into a volume: slices sorted along the
// normal by ImagePositionPatient, spacing from positions (never SliceThickness), and
// every inconsistency reported as a named issue by severity.
#include <filesystem>
#include <string>
#include <vector>

#include "core/dicom/generic_header.h"
#include "core/image/volume.h"

namespace divitor::dicom {

enum class Severity { Warning, Error };

struct SeriesIssue {
  Severity severity = Severity::Warning;
  std::string code;     // stable name: missing-slices, uneven-spacing, duplicate-position,
                        // mixed-orientation, mixed-size, mixed-series, gantry-tilt, not-dicom, ...
  std::string message;  // names the files/instances concerned
};

struct SliceSource {
  std::filesystem::path file;
  int frame = 0;
};

struct AssembledSeries {
  GenericHeader header;              // geometry filled; instances in slice order
  std::vector<SliceSource> slices;   // parallel to header.instances
  std::vector<SeriesIssue> issues;
  bool ok() const;                   // true when no issue has Severity::Error
  std::string errorSummary() const;  // the Error issues, one per line
};

struct AssembleOptions {
  std::string seriesInstanceUid;  // pick this series when the files hold several; empty: there must be one
};

// Files to consider: regular files given, and everything under directories given (recursively).
std::vector<std::filesystem::path> collectFiles(const std::vector<std::filesystem::path>& paths);

// Reads headers only (pixel data deferred). Files that are not DICOM are reported as
// a not-dicom warning and skipped; no readable instance at all is an Error issue.
AssembledSeries assembleSeries(const std::vector<std::filesystem::path>& files, const AssembleOptions& options = {});

// Decodes every slice into a Volume (int16 HU). Throws BadInput with the error summary
// when the series has Error issues.
Volume loadVolume(const AssembledSeries& series);

}  // namespace divitor::dicom
