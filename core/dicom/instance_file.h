#pragma once
// Reading one CT file: DICOM 3 Part 10, or a bare dataset without preamble or meta
// header (ACR-NEMA 2.0 / "DICOM 2"), in any byte order and VR encoding, deflated or
// with pixel data compressed in a syntax DCMTK or OpenJPEG decodes. Enhanced CT
// multi-frame files give one InstanceHeader per frame.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

enum class PixelLoad {
  Deferred,  // parse the header now, read pixel data only when a frame is decoded
  Eager,     // read everything now (e.g. before the file goes away)
};

class InstanceFile {
 public:
  // Throws divitor::Error (BadInput naming the file and tag/offset, Unsupported naming
  // the transfer syntax, Io) and never crashes on hostile input.
  static InstanceFile open(const std::filesystem::path& path, PixelLoad load = PixelLoad::Deferred);
  static InstanceFile fromBuffer(std::span<const uint8_t> bytes, const std::string& name);

  InstanceFile(InstanceFile&&) noexcept;
  InstanceFile& operator=(InstanceFile&&) noexcept;
  ~InstanceFile();

  // Patient/study/series/equipment of this file and one InstanceHeader per frame.
  // Series geometry is not assembled here (see series.h).
  const GenericHeader& header() const;
  size_t frameCount() const;
  const std::string& name() const;  // the path or buffer name used in error messages

  // Decodes one frame into out (rows*columns values): stored value * slope + intercept,
  // rounded and clamped to int16 (HU for CT). Throws BadInput when the pixel data is
  // missing, short or corrupt, Unsupported for a transfer syntax nothing here decodes.
  void decodeHu(size_t frame, std::span<int16_t> out) const;

  struct Impl;

 private:
  explicit InstanceFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace divitor::dicom
