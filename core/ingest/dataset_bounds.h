#pragma once
// The gate in front of DCMTK's parser: a received dataset's shape (sequence nesting depth,
// element count, value lengths) is measured by a small iterative scanner over its bytes and
// refused past configured limits before DCMTK, whose parser recurses once per sequence and
// item, ever sees it (an 8,000-deep private sequence overflowed its thread's stack). The
// scanner follows the encoding as DCMTK reads it: explicit or implicit VR, little or big
// endian, deflated, defined and undefined lengths, item and sequence delimiters, UN with an
// undefined length read as an implicit little endian sequence, encapsulated pixel data; in
// implicit VR an element is a sequence when DCMTK's dictionary says so (private tags under
// their private creator) or when its length is undefined. Its own memory is bounded by the
// depth limit; it never recurses.
#include <cstdint>
#include <filesystem>
#include <span>

namespace divitor::ingest {

struct DatasetLimits {
  int maxDepth = 64;                            // sequences nested in sequences (a flat dataset: 0)
  std::uint64_t maxElements = 500000;           // elements, items and fragments together
  std::uint64_t maxValueLength = 1ull << 30;    // one element's (or fragment's) value, bytes
  // A deflated dataset's size once inflated: DCMTK inflates it whole into memory, so a few
  // KB of deflate (which reaches ~1000:1) could otherwise cost gigabytes per association.
  std::uint64_t maxInflatedBytes = 256ull << 20;
};

struct DatasetShape {
  int depth = 0;
  std::uint64_t elements = 0;
  std::uint64_t longestValue = 0;
};

// A Part 10 file (preamble, "DICM", meta group with its group length, dataset in the meta's
// transfer syntax) or a bare dataset (explicit or implicit VR little endian, detected).
// Throws BadInput "FILE: ..." naming the offset and tag when a limit is exceeded (for a
// deflated dataset also its inflated size) or the
// structure is broken (a value or item running past its container, an unclosed sequence,
// an unknown VR); Io when the file cannot be read.
DatasetShape checkDatasetBounds(const std::filesystem::path& file, const DatasetLimits& limits);

// The same over bytes in memory (for the fuzzer); where names them in errors.
DatasetShape checkDatasetBounds(std::span<const std::uint8_t> bytes, const DatasetLimits& limits, const char* where);

// The stack a thread needs for DCMTK to parse a dataset nested limits.maxDepth deep (and
// read its header values): a fixed base plus a per-level allowance measured with margin.
std::size_t parserStackBytes(const DatasetLimits& limits);

}  // namespace divitor::ingest
