#pragma once
// Parsing a file or memory buffer into a DCMTK object: Part 10 (preamble + meta) or a
// bare dataset (ACR-NEMA 2.0 / "DICOM 2"), transfer syntax detected by DCMTK when
// there is no meta header. Input that is not DICOM at all is refused before DCMTK
// sees it (no 'DICM' at 128 and no plausible first tag), so garbage never turns into
// a dataset of garbage elements.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include <dcmtk/dcmdata/dcfilefo.h>

#include "core/dicom/instance_file.h"

namespace divitor::dicom {

struct ParsedDicom {
  std::unique_ptr<DcmFileFormat> file;
  bool hasMetaHeader = false;
  std::string transferSyntaxUid;  // from (0002,0010), else the syntax DCMTK detected
  bool transferSyntaxDetected = false;  // true when not from the meta header
};

// Deferred: values longer than kDeferredValueLength (pixel data) stay on disk until
// first used; the file must then stay in place while the object lives.
ParsedDicom parseDicomFile(const std::filesystem::path& path, PixelLoad load);

// A buffer is parsed from an anonymous in-memory file (memfd) holding a copy of it, so
// that DCMTK treats it as a file: values over kDeferredValueLength are skipped, not
// allocated, and a declared length beyond the end fails without allocating it (from a
// buffer stream DCMTK would allocate whatever length a hostile header declares).
// The memory file must outlive the parsed object.
class MemoryFile {
 public:
  explicit MemoryFile(std::span<const uint8_t> bytes);  // throws Io
  ~MemoryFile();
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  int fd_ = -1;
  std::filesystem::path path_;
};

ParsedDicom parseDicomBuffer(std::span<const uint8_t> bytes, const MemoryFile& file, const std::string& name);

inline constexpr uint32_t kDeferredValueLength = 4096;

}  // namespace divitor::dicom
