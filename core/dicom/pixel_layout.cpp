#include "core/dicom/pixel_layout.h"

#include <limits>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include "core/dicom/element_values.h"
#include "core/error/error.h"

namespace divitor::dicom {

namespace {

int requiredInt(DcmItem& dataset, const DcmTagKey& tag, const std::string& where) {
  const auto value = integer(dataset, tag, where);
  if (!value) throwBadInput(where, tagLabel(tag) + ": missing");
  return static_cast<int>(*value);
}

int optionalInt(DcmItem& dataset, const DcmTagKey& tag, const std::string& where, int absent) {
  const auto value = integer(dataset, tag, where);
  return value ? static_cast<int>(*value) : absent;
}

std::string bytes(uint64_t n) { return std::to_string(n) + " bytes"; }

}  // namespace

PixelEncoding readPixelEncoding(DcmItem& dataset, const std::string& where) {
  PixelEncoding e;
  e.rows = requiredInt(dataset, DCM_Rows, where);
  e.columns = requiredInt(dataset, DCM_Columns, where);
  e.bitsAllocated = requiredInt(dataset, DCM_BitsAllocated, where);
  e.bitsStored = optionalInt(dataset, DCM_BitsStored, where, 0);
  e.highBit = optionalInt(dataset, DCM_HighBit, where, 0);
  e.isSigned = optionalInt(dataset, DCM_PixelRepresentation, where, 0) != 0;
  e.samplesPerPixel = optionalInt(dataset, DCM_SamplesPerPixel, where, 1);
  if (auto photometric = rawText(dataset, DCM_PhotometricInterpretation)) e.photometric = *photometric;

  if (e.rows <= 0 || e.rows > 65535) throwBadInput(where, tagLabel(DCM_Rows) + ": " + std::to_string(e.rows) + " is not a valid image height");
  if (e.columns <= 0 || e.columns > 65535)
    throwBadInput(where, tagLabel(DCM_Columns) + ": " + std::to_string(e.columns) + " is not a valid image width");
  if (e.bitsAllocated != 8 && e.bitsAllocated != 16 && e.bitsAllocated != 32)
    throwBadInput(where, tagLabel(DCM_BitsAllocated) + ": " + std::to_string(e.bitsAllocated) + " (8, 16 or 32 expected)");
  if (e.bitsStored < 0 || e.bitsStored > e.bitsAllocated)
    throwBadInput(where, tagLabel(DCM_BitsStored) + ": " + std::to_string(e.bitsStored) + " with BitsAllocated " +
                             std::to_string(e.bitsAllocated));
  const int stored = e.bitsStored > 0 ? e.bitsStored : e.bitsAllocated;
  if (e.highBit < 0 || e.highBit >= e.bitsAllocated || (e.bitsStored > 0 && e.highBit > 0 && e.highBit + 1 < stored))
    throwBadInput(where, tagLabel(DCM_HighBit) + ": " + std::to_string(e.highBit) + " with BitsStored " +
                             std::to_string(stored) + " and BitsAllocated " + std::to_string(e.bitsAllocated));
  if (e.samplesPerPixel != 1 && e.samplesPerPixel != 3)
    throwBadInput(where, tagLabel(DCM_SamplesPerPixel) + ": " + std::to_string(e.samplesPerPixel) + " (1 or 3 expected)");
  return e;
}

size_t readFrameCount(DcmItem& dataset, const std::string& where) {
  const auto frames = integer(dataset, DCM_NumberOfFrames, where);
  if (!frames) return 1;
  if (*frames < 1) throwBadInput(where, tagLabel(DCM_NumberOfFrames) + ": " + std::to_string(*frames) + " frames");
  return static_cast<size_t>(*frames);
}

uint64_t frameByteCount(const PixelEncoding& e) {
  return static_cast<uint64_t>(e.rows) * static_cast<uint64_t>(e.columns) * static_cast<uint64_t>(e.samplesPerPixel) *
         static_cast<uint64_t>(e.bitsAllocated / 8);
}

DcmPixelData* findPixelData(DcmDataset& dataset) {
  DcmElement* element = nullptr;
  if (dataset.findAndGetElement(DCM_PixelData, element, OFFalse).bad() || !element) return nullptr;
  if (element->ident() != EVR_PixelData) return nullptr;
  return static_cast<DcmPixelData*>(element);
}

DcmPixelSequence* encapsulatedFragments(DcmPixelData& pixelData) {
  E_TransferSyntax xfer = EXS_Unknown;
  const DcmRepresentationParameter* parameter = nullptr;
  pixelData.getOriginalRepresentationKey(xfer, parameter);
  if (!DcmXfer(xfer).isEncapsulated()) return nullptr;
  DcmPixelSequence* sequence = nullptr;
  if (pixelData.getEncapsulatedRepresentation(xfer, parameter, sequence).bad()) return nullptr;
  return sequence;
}

void checkPixelData(DcmDataset& dataset, const PixelEncoding& encoding, size_t frames, const TransferSyntax& syntax,
                    const std::string& where) {
  const std::string tag = tagLabel(DCM_PixelData);
  DcmElement* anyPixelData = nullptr;
  if (dataset.findAndGetElement(DCM_PixelData, anyPixelData, OFFalse).bad() || !anyPixelData)
    throwBadInput(where, tag + ": missing (no image in this file)");
  DcmPixelData* pixelData = findPixelData(dataset);
  if (!pixelData) throwBadInput(where, tag + ": not a pixel data element");
  const uint64_t frameBytes = frameByteCount(encoding);
  if (frameBytes >= std::numeric_limits<Uint32>::max())
    throwBadInput(where, "(0028,0010) Rows x (0028,0011) Columns: one frame would take " + bytes(frameBytes));

  if (DcmPixelSequence* fragments = encapsulatedFragments(*pixelData)) {
    const unsigned long count = fragments->card();
    if (count < 2) throwBadInput(where, tag + ": encapsulated pixel data has no fragment");
    if (frames > count - 1)
      throwBadInput(where, tag + ": " + std::to_string(count - 1) + " fragments for " + std::to_string(frames) +
                               " frames in (0028,0008) NumberOfFrames");
    return;
  }
  if (syntax.codec == PixelCodec::Unsupported)
    throwUnsupported(where, "(0002,0010) TransferSyntaxUID " + transferSyntaxLabel(syntax) +
                                ": pixel data in this transfer syntax cannot be decoded");
  if (syntax.codec != PixelCodec::Native)
    throwBadInput(where, tag + ": native pixel data in a file declaring " + transferSyntaxLabel(syntax));
  const uint64_t length = pixelData->getLengthField();
  if (length == DCM_UndefinedLength) throwBadInput(where, tag + ": undefined length in a native transfer syntax");
  if (length / frameBytes < frames)
    throwBadInput(where, tag + ": " + bytes(length) + " but Rows x Columns x Samples x BitsAllocated/8 x frames (" +
                             std::to_string(encoding.rows) + " x " + std::to_string(encoding.columns) + " x " +
                             std::to_string(encoding.samplesPerPixel) + " x " + std::to_string(encoding.bitsAllocated / 8) +
                             " x " + std::to_string(frames) + ") needs " + bytes(frameBytes * frames));
  const uint64_t expected = frameBytes * frames;
  if (length > expected + 1)  // +1: the pad byte of an odd length
    throwBadInput(where, tag + ": " + bytes(length) + " where Rows x Columns x Samples x BitsAllocated/8 x frames needs " +
                             bytes(expected));
}

}  // namespace divitor::dicom
