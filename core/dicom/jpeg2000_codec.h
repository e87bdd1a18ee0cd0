#pragma once
// JPEG 2000 decoding (transfer syntaxes 1.2.840.10008.1.2.4.90 / .91) with OpenJPEG
// from a memory stream: DCMTK has no JPEG 2000 codec. A raw codestream (FF4F) and a
// JP2 file (signature box) are both accepted.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace divitor::dicom {

struct Jpeg2000Image {
  uint32_t width = 0, height = 0;
  uint32_t precision = 0;
  bool isSigned = false;
  std::vector<int32_t> samples;  // first component, row by row
};

// Throws BadInput naming `where` when the stream is corrupt or its size is not
// expectedWidth x expectedHeight (checked on the header, before the image is decoded,
// so a corrupt header cannot make OpenJPEG allocate an absurd image).
Jpeg2000Image decodeJpeg2000(std::span<const uint8_t> stream, uint32_t expectedWidth, uint32_t expectedHeight,
                             const std::string& where);

// True when the bytes start a JPEG 2000 codestream or a JP2 file.
bool startsJpeg2000(std::span<const uint8_t> bytes);

}  // namespace divitor::dicom
