#pragma once
// Decoding one frame of an instance to int16 HU: native pixel data read straight
// from the (possibly deferred) element, DCMTK codecs for JPEG / JPEG-LS (any warning
// they log while decoding is an error: they log, then fill, missing pixels), our own
// RLE decoder (rle_codec.h) and OpenJPEG for JPEG 2000. Keeps what makes repeated decodes of one file cheap: an
// open file handle and where each frame's fragments start.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <dcmtk/dcmdata/dcfcache.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcpixel.h>

#include "core/dicom/generic_header.h"
#include "core/dicom/transfer_syntax.h"

namespace divitor::dicom {

class FrameDecoder {
 public:
  // file must outlive the decoder. Not thread-safe: the caller serialises decodes.
  FrameDecoder(DcmFileFormat& file, TransferSyntax syntax, size_t frameCount, std::string where);

  // Precondition: out.size() == rows * columns of `frame`'s header.
  void decodeHu(size_t frame, const InstanceHeader& header, std::span<int16_t> out);

 private:
  void decodeNativeOrDcmtk(size_t frame, const InstanceHeader& header, std::span<int16_t> out);
  void decodeJpeg2000Frame(size_t frame, const InstanceHeader& header, std::span<int16_t> out);
  void decodeRle(size_t frame, const InstanceHeader& header, std::span<int16_t> out);
  // The frame's fragments joined (encapsulated syntaxes decoded here, not by DCMTK).
  std::vector<uint8_t> frameStream(size_t frame, bool (*startsFrame)(std::span<const uint8_t>));
  void bufferToHu(const InstanceHeader& header, std::span<int16_t> out);
  void ensureBuffer(size_t bytes);
  void refuseOddFragmentsBeforeOthers(DcmPixelData& pixelData);
  uint32_t startFragment(size_t frame, const InstanceHeader& header);
  void decodeRaw(size_t frame, uint32_t& start, const InstanceHeader& header);

  DcmFileFormat& file_;
  TransferSyntax syntax_;
  size_t frameCount_;
  std::string where_;
  DcmFileCache cache_;
  std::vector<uint32_t> startFragments_;  // per frame, 0 = not known yet
  // One raw frame, not zero-filled: a hostile header declaring a huge compressed frame
  // costs address space, not memory, until the decoder (which fails early) writes to it.
  std::unique_ptr<uint8_t[]> buffer_;
  size_t bufferSize_ = 0;
  bool fragmentsChecked_ = false;
};

}  // namespace divitor::dicom
