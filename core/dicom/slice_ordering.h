#pragma once
// The pure logic of series assembly, over instance headers only (no files, no pixels):
// which series the instances belong to, the slice order along the normal, the slice
// spacing from the positions, and every inconsistency as a named issue by severity.
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

enum class Severity { Warning, Error };

struct SeriesIssue {
  Severity severity = Severity::Warning;
  std::string code;     // stable name, see the README section "Volumes"
  std::string message;  // names the files/instances concerned
  friend bool operator==(const SeriesIssue&, const SeriesIssue&) = default;
};

struct SliceOrderingOptions {
  // Largest deviation, as a fraction of the slice step, of a slice's position from the
  // uniform grid that is still accepted (as an uneven-spacing warning). Beyond it the
  // series is either missing slices or unevenly spaced (both errors by default).
  double unevenTolerance = 0.1;
  // Fill missing slices by linear interpolation between their neighbours (warning)
  // instead of refusing the series (error).
  bool allowMissingSlices = false;
};

// Answers whether the pixels of two instances (indices into the headers given to
// orderSlices) are identical; used only for instances at the same position.
using SamePixels = std::function<bool(size_t, size_t)>;

struct SliceOrdering {
  std::vector<size_t> order;     // indices into the input, in slice order (identical duplicates dropped)
  std::vector<int> sliceIndex;   // volume slice k of each entry of order (gaps: filled slices)
  SeriesGeometry geometry;       // valid only when no Error issue
  std::vector<SeriesIssue> issues;
  bool ok() const;
};

// Sorts the instances of ONE series along the slice normal (row × column cosines;
// key = dot(position, normal)), derives spacing and origin, and detects mixed size,
// pixel spacing, orientation and encoding, missing positions, duplicate positions,
// missing slices, uneven spacing and gantry tilt. samePixels may be empty: duplicate
// positions then count as different pixels unless the SOP instance and frame are the same.
SliceOrdering orderSlices(const std::vector<InstanceHeader>& instances, const SliceOrderingOptions& options = {},
                          const SamePixels& samePixels = {});

// Instance indices grouped by SeriesInstanceUID (an empty UID is its own group).
std::map<std::string, std::vector<size_t>> groupBySeries(const std::vector<std::string>& seriesUids);

// "FILE" or "FILE frame N" (or the SOP instance UID for a header without a file name).
std::string describeInstance(const InstanceHeader& instance);

}  // namespace divitor::dicom
