#pragma once
// DICOM RLE Lossless (PS3.5 Annex G) decoded here rather than by DCMTK: DCMTK's
// per-frame RLE decoder reads one fragment per frame and, for a frame spread over
// several fragments, fills the rest of the frame with made-up pixels after a warning.
// This decoder takes the frame's whole byte stream (its fragments joined) and either
// gives every byte of the frame or throws.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace divitor::dicom {

struct RleFrameLayout {
  size_t pixels = 0;         // rows x columns
  int samplesPerPixel = 1;   // 1..3
  int bytesPerSample = 2;    // BitsAllocated / 8: 1, 2 or 4
  bool planar = false;       // (0028,0006) PlanarConfiguration 1: colour-by-plane output
};

// Decodes one RLE frame into `out` (pixels x samples x bytesPerSample bytes, samples
// in this host's byte order, interleaved unless layout.planar).
// @throws BadInput "<where>: frame N: ..." when the header's segment count or offsets do
//         not fit the stream or the layout, or a segment decodes to more or fewer bytes
//         than the frame's pixels.
void decodeRleFrame(std::span<const uint8_t> stream, const RleFrameLayout& layout, std::span<uint8_t> out,
                    const std::string& where, size_t frame);

}  // namespace divitor::dicom
