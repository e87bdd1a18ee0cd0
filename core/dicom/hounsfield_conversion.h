#pragma once
// Stored pixel values → int16 HU: extract the BitsStored bits below HighBit (sign-
// extended when PixelRepresentation is 1), apply RescaleSlope/Intercept, round to
// nearest and clamp to int16. One tight loop per raw type, an integer-only loop for
// the common slope 1 / integer intercept case.
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

// raw: one frame's samples, in local byte order, of BitsAllocated bits each
// (uint8_t, uint16_t or uint32_t). Precondition: raw.size() == out.size().
void storedToHu(std::span<const uint8_t> raw, const PixelEncoding& encoding, const Rescale& rescale,
                std::span<int16_t> out);
void storedToHu(std::span<const uint16_t> raw, const PixelEncoding& encoding, const Rescale& rescale,
                std::span<int16_t> out);
void storedToHu(std::span<const uint32_t> raw, const PixelEncoding& encoding, const Rescale& rescale,
                std::span<int16_t> out);

// Decoded sample values (a codec already applied sign and precision; `valuesSigned`
// says whether they are signed). Precondition: values.size() == out.size().
void valuesToHu(std::span<const int32_t> values, bool valuesSigned, const PixelEncoding& encoding,
                const Rescale& rescale, std::span<int16_t> out);

}  // namespace divitor::dicom
