#pragma once
// What a transfer syntax means for pixel decoding, and its name for messages.
#include <string>

namespace divitor::dicom {

enum class PixelCodec {
  Native,       // uncompressed (implicit/explicit VR, either byte order, deflated dataset)
  Dcmtk,        // encapsulated, decoded by a DCMTK codec (JPEG, JPEG-LS)
  Rle,          // encapsulated RLE Lossless, decoded by rle_codec.h
  Jpeg2000,     // encapsulated JPEG 2000 (.4.90 / .4.91), decoded with OpenJPEG
  Unsupported,  // anything else (vendor or private compression, JPEG 2000 Part 2, video, ...)
};

struct TransferSyntax {
  std::string uid;
  std::string name;  // DCMTK's name, or "unknown transfer syntax"
  PixelCodec codec = PixelCodec::Unsupported;
};

TransferSyntax describeTransferSyntax(const std::string& uid);

// "1.2.840.10008.1.2.4.100 (MPEG2 Main Profile @ Main Level)" for error messages.
std::string transferSyntaxLabel(const TransferSyntax& syntax);

// Registers DCMTK's JPEG, JPEG-LS and RLE decoders once per process (thread-safe).
void registerDcmtkDecoders();

}  // namespace divitor::dicom
