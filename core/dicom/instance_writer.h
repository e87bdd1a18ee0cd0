#pragma once
// Writing one CT instance (a GenericHeader's series parts, one InstanceHeader and its
// HU pixels) as a DICOM file with DCMTK, in a chosen encoding: DICOM 3 Part 10 in any
// of the transfer syntaxes below, or a bare ACR-NEMA / "DICOM 2" style dataset. The
// phantom uses it to exercise every path of the reader.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

// Names accepted by transferSyntaxFromName (and `divitor phantom --transfer-syntax`).
enum class WriteSyntax {
  ImplicitLittle,  // implicit-le       1.2.840.10008.1.2
  ExplicitLittle,  // explicit-le       1.2.840.10008.1.2.1
  ExplicitBig,     // explicit-be       1.2.840.10008.1.2.2 (retired, still sent by old consoles)
  Deflated,        // deflate           1.2.840.10008.1.2.1.99
  Rle,             // rle               1.2.840.10008.1.2.5
  JpegLossless,    // jpeg-lossless     1.2.840.10008.1.2.4.70 (process 14, selection value 1)
  JpegLossless57,  // jpeg-lossless-57  1.2.840.10008.1.2.4.57 (process 14, predictor 6)
  JpegLs,          // jpeg-ls           1.2.840.10008.1.2.4.80 (lossless)
  Jpeg2000,        // jpeg2000          1.2.840.10008.1.2.4.90 (lossless only, via OpenJPEG)
};

const char* writeSyntaxName(WriteSyntax syntax);
const char* writeSyntaxUid(WriteSyntax syntax);
// Throws a Usage error listing the valid names on an unknown name.
WriteSyntax writeSyntaxFromName(const std::string& name);
std::vector<std::string> writeSyntaxNames();

struct WriteOptions {
  WriteSyntax syntax = WriteSyntax::ExplicitLittle;
  // A bare dataset: no preamble, no meta header, implicit VR little endian, the retired
  // ImagePosition (0020,0030) / ImageOrientation (0020,0035) instead of the standard tags.
  // syntax is ignored.
  bool acrNema = false;
  std::string frameOfReferenceUid;  // GenericHeader does not carry it; empty: not written
};

// Writes path through a temporary file in the same directory and a rename, so that a
// reader never sees a half-written file.
// Pre: hu.size() == rows*columns of instance.pixel; bitsAllocated 16, samplesPerPixel 1;
//      every HU value maps through the rescale to a stored value that bitsStored and the
//      signedness can hold (else BadInput naming the SOP instance UID); rescale slope != 0.
// Throws Io when the file cannot be written, Internal when DCMTK refuses to encode.
void writeInstance(const std::filesystem::path& path, const GenericHeader& series, const InstanceHeader& instance,
                   std::span<const int16_t> hu, const WriteOptions& options);

}  // namespace divitor::dicom
