#pragma once
// The pixel encoding of an image (Rows, Columns, Bits Allocated/Stored, High Bit,
// Pixel Representation, Samples per Pixel, Photometric Interpretation), the number
// of frames, and the check that the Pixel Data element can hold them. Hostile values
// (zero or absurd dimensions, 12-bit allocation, a 65535x65535 image in 256 bytes)
// are refused here, before anything is allocated for them.
#include <cstddef>
#include <cstdint>
#include <string>

#include <dcmtk/dcmdata/dcdatset.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>

#include "core/dicom/generic_header.h"
#include "core/dicom/transfer_syntax.h"

namespace divitor::dicom {

// Throws BadInput naming the tag. BitsStored/HighBit absent are recorded as 0.
PixelEncoding readPixelEncoding(DcmItem& dataset, const std::string& where);

// NumberOfFrames (0028,0008), 1 when absent; throws BadInput for 0, negative or non-integer.
size_t readFrameCount(DcmItem& dataset, const std::string& where);

// Bytes of one uncompressed frame.
uint64_t frameByteCount(const PixelEncoding& encoding);

// The (7FE0,0010) element, or nullptr.
DcmPixelData* findPixelData(DcmDataset& dataset);
// The fragments of encapsulated pixel data (item 0 is the basic offset table), or nullptr when native.
DcmPixelSequence* encapsulatedFragments(DcmPixelData& pixelData);

// Throws BadInput when Pixel Data is absent, shorter or longer than the frames need
// (native), or has fewer fragments than frames (encapsulated).
void checkPixelData(DcmDataset& dataset, const PixelEncoding& encoding, size_t frames, const TransferSyntax& syntax,
                    const std::string& where);

}  // namespace divitor::dicom
