#include "core/dicom/frame_decoding.h"

#include <cstring>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpxitem.h>

#include "core/dicom/dcmtk_warnings.h"
#include "core/dicom/hounsfield_conversion.h"
#include "core/dicom/jpeg2000_codec.h"
#include "core/dicom/pixel_layout.h"
#include "core/dicom/rle_codec.h"
#include "core/error/error.h"

namespace divitor::dicom {

namespace {

const std::string kPixelDataTag = "(7FE0,0010) PixelData";

struct Fragment {
  const uint8_t* data = nullptr;
  uint32_t length = 0;
  uint64_t offset = 0;  // from the first fragment's item tag, as in the basic offset table
};

std::vector<Fragment> loadFragments(DcmPixelSequence& sequence, const std::string& where) {
  std::vector<Fragment> fragments;
  uint64_t offset = 0;
  for (unsigned long i = 1; i < sequence.card(); ++i) {
    DcmPixelItem* item = nullptr;
    if (sequence.getItem(item, i).bad() || !item) throwBadInput(where, kPixelDataTag + ": fragment " + std::to_string(i) + " missing");
    Uint8* data = nullptr;
    const Uint32 length = item->getLength();
    if (length > 0 && (item->getUint8Array(data).bad() || !data))
      throwBadInput(where, kPixelDataTag + ": fragment " + std::to_string(i) + " cannot be read");
    fragments.push_back({data, length, offset});
    offset += 8 + static_cast<uint64_t>(length);
  }
  return fragments;
}

std::vector<uint32_t> basicOffsetTable(DcmPixelSequence& sequence, const std::string& where) {
  DcmPixelItem* table = nullptr;
  if (sequence.getItem(table, 0).bad() || !table || table->getLength() == 0) return {};
  Uint8* data = nullptr;
  const Uint32 length = table->getLength();
  if (length % 4 != 0 || table->getUint8Array(data).bad() || !data)
    throwBadInput(where, kPixelDataTag + ": basic offset table of " + std::to_string(length) + " bytes");
  std::vector<uint32_t> offsets(length / 4);
  for (size_t i = 0; i < offsets.size(); ++i)
    offsets[i] = static_cast<uint32_t>(data[4 * i] | (data[4 * i + 1] << 8) | (data[4 * i + 2] << 16)) |
                 (static_cast<uint32_t>(data[4 * i + 3]) << 24);
  return offsets;
}

// Whether a fragment starts a frame's compressed stream; nullptr for codecs whose streams
// cannot be told from continuations (RLE: one fragment per frame, PS3.5 A.4.2).
using StartsFrame = bool (*)(std::span<const uint8_t>);

// Indices [first, last) of the fragments of `frame`: from the offset table, one
// fragment per frame, all fragments for a single frame, or else by finding the
// fragments that start a frame's stream.
std::pair<size_t, size_t> frameFragments(const std::vector<Fragment>& fragments, const std::vector<uint32_t>& table,
                                         size_t frame, size_t frames, StartsFrame startsFrame, const std::string& where) {
  if (!table.empty()) {
    if (table.size() != frames)
      throwBadInput(where, kPixelDataTag + ": basic offset table has " + std::to_string(table.size()) + " entries for " +
                               std::to_string(frames) + " frames");
    const uint64_t begin = table[frame];
    const uint64_t end = frame + 1 < frames ? table[frame + 1] : UINT64_MAX;
    size_t first = fragments.size(), last = fragments.size();
    for (size_t i = 0; i < fragments.size(); ++i) {
      if (fragments[i].offset == begin) first = i;
      if (first != fragments.size() && fragments[i].offset >= end) {
        last = i;
        break;
      }
    }
    if (first == fragments.size() || first >= last)
      throwBadInput(where, kPixelDataTag + ": basic offset table entry " + std::to_string(frame) + " (" +
                               std::to_string(begin) + ") is not at a fragment");
    return {first, last};
  }
  if (fragments.size() == frames) return {frame, frame + 1};
  if (frames == 1) return {0, fragments.size()};
  if (!startsFrame)
    throwBadInput(where, kPixelDataTag + ": " + std::to_string(fragments.size()) + " fragments for " +
                             std::to_string(frames) + " frames and no basic offset table to say which is which");
  std::vector<size_t> starts;
  for (size_t i = 0; i < fragments.size(); ++i)
    if (startsFrame({fragments[i].data, fragments[i].length})) starts.push_back(i);
  if (starts.size() != frames || starts.front() != 0)
    throwBadInput(where, kPixelDataTag + ": " + std::to_string(starts.size()) + " frame streams in " +
                             std::to_string(fragments.size()) + " fragments for " + std::to_string(frames) + " frames");
  return {starts[frame], frame + 1 < frames ? starts[frame + 1] : fragments.size()};
}

}  // namespace

FrameDecoder::FrameDecoder(DcmFileFormat& file, TransferSyntax syntax, size_t frameCount, std::string where)
    : file_(file), syntax_(std::move(syntax)), frameCount_(frameCount), where_(std::move(where)),
      startFragments_(frameCount, 0) {
  if (!startFragments_.empty()) startFragments_[0] = 1;
}

void FrameDecoder::decodeHu(size_t frame, const InstanceHeader& header, std::span<int16_t> out) {
  const auto pixels = static_cast<size_t>(header.pixel.rows) * static_cast<size_t>(header.pixel.columns);
  if (frame >= frameCount_)
    throw Error(ErrorKind::Internal, where_, "frame " + std::to_string(frame) + " requested, the file has " + std::to_string(frameCount_));
  if (out.size() != pixels)
    throw Error(ErrorKind::Internal, where_, "decodeHu: output holds " + std::to_string(out.size()) + " values for " +
                                                 std::to_string(pixels) + " pixels");
  if (header.pixel.samplesPerPixel != 1)
    throwUnsupported(where_, "(0028,0002) SamplesPerPixel " + std::to_string(header.pixel.samplesPerPixel) +
                                 " (" + header.pixel.photometric + "): only greyscale images give HU");
  switch (syntax_.codec) {
    case PixelCodec::Native:
    case PixelCodec::Dcmtk:
      decodeNativeOrDcmtk(frame, header, out);
      return;
    case PixelCodec::Jpeg2000:
      decodeJpeg2000Frame(frame, header, out);
      return;
    case PixelCodec::Rle:
      decodeRle(frame, header, out);
      return;
    case PixelCodec::Unsupported:
      break;
  }
  throwUnsupported(where_, "(0002,0010) TransferSyntaxUID " + transferSyntaxLabel(syntax_) + ": pixel data cannot be decoded");
}

void FrameDecoder::decodeRaw(size_t frame, uint32_t& start, const InstanceHeader& header) {
  DcmDataset& dataset = *file_.getDataset();
  DcmPixelData* pixelData = findPixelData(dataset);
  if (!pixelData) throwBadInput(where_, kPixelDataTag + ": missing");
  const uint64_t bytes = frameByteCount(header.pixel);
  const auto needed = static_cast<size_t>(bytes + (bytes % 2));  // DCMTK wants an even buffer
  ensureBuffer(needed);
  OFCondition status;
  DcmtkWarningCapture warnings;
  if (syntax_.codec == PixelCodec::Native) {
    // Straight from the element (or the file, when deferred), swapped to local byte
    // order; DCMTK's getUncompressedFrame would insist on tags ACR-NEMA files lack.
    status = pixelData->getPartialValue(buffer_.get(), static_cast<Uint32>(frame * bytes), static_cast<Uint32>(bytes),
                                        &cache_);
  } else {
    if (!fragmentsChecked_) {
      refuseOddFragmentsBeforeOthers(*pixelData);
      fragmentsChecked_ = true;
    }
    OFString colorModel;
    status = pixelData->getUncompressedFrame(&dataset, static_cast<Uint32>(frame), start, buffer_.get(),
                                             static_cast<Uint32>(needed), colorModel, &cache_);
  }
  if (status.bad())
    throwBadInput(where_, kPixelDataTag + ": frame " + std::to_string(frame) + " cannot be decoded (" +
                              transferSyntaxLabel(syntax_) + "): " + status.text());
  // DCMTK's codecs report missing or filled pixels only as warnings: never an image.
  if (!warnings.messages().empty()) {
    std::string said;
    for (const std::string& m : warnings.messages()) said += (said.empty() ? "" : "; ") + m;
    throwBadInput(where_, kPixelDataTag + ": frame " + std::to_string(frame) + " (" + transferSyntaxLabel(syntax_) +
                              "): the decoder warned: " + said);
  }
}

void FrameDecoder::ensureBuffer(size_t bytes) {
  if (bufferSize_ >= bytes) return;
  buffer_.reset(new uint8_t[bytes]);
  bufferSize_ = bytes;
}

// PS3.5 A.4: items have even lengths. DCMTK reads an odd item with a pad byte its JPEG
// codecs then take for data when the stream goes on in the next item: wrong pixels, no
// warning. So such a file is refused (our own RLE and JPEG 2000 paths join the exact bytes).
void FrameDecoder::refuseOddFragmentsBeforeOthers(DcmPixelData& pixelData) {
  DcmPixelSequence* sequence = encapsulatedFragments(pixelData);
  if (!sequence) return;
  const std::vector<Fragment> fragments = loadFragments(*sequence, where_);
  for (size_t i = 0; i + 1 < fragments.size(); ++i)
    if (fragments[i].length % 2 != 0)
      throwBadInput(where_, kPixelDataTag + ": fragment " + std::to_string(i + 1) + " has an odd length (" +
                                std::to_string(fragments[i].length) + " bytes) and more fragments follow: " +
                                transferSyntaxLabel(syntax_) + " would decode it wrongly");
}

uint32_t FrameDecoder::startFragment(size_t frame, const InstanceHeader& header) {
  if (syntax_.codec != PixelCodec::Dcmtk || startFragments_[frame] != 0) return startFragments_[frame];
  // Fragments of frame k are only known once frame k-1 is decoded when the offset
  // table is empty and frames span several fragments: walk up from the last known one.
  size_t known = frame;
  while (startFragments_[known] == 0) --known;
  for (size_t k = known; k < frame; ++k) {
    uint32_t start = startFragments_[k];
    decodeRaw(k, start, header);
    if (k + 1 < startFragments_.size() && start != 0) startFragments_[k + 1] = start;
    if (start == 0) break;
  }
  return startFragments_[frame];
}

void FrameDecoder::decodeNativeOrDcmtk(size_t frame, const InstanceHeader& header, std::span<int16_t> out) {
  uint32_t start = startFragment(frame, header);
  decodeRaw(frame, start, header);
  if (syntax_.codec == PixelCodec::Dcmtk && frame + 1 < startFragments_.size() && start != 0)
    startFragments_[frame + 1] = start;
  bufferToHu(header, out);
}

void FrameDecoder::decodeRle(size_t frame, const InstanceHeader& header, std::span<int16_t> out) {
  const std::vector<uint8_t> stream = frameStream(frame, nullptr);
  RleFrameLayout layout;
  layout.pixels = out.size();
  layout.samplesPerPixel = header.pixel.samplesPerPixel;
  layout.bytesPerSample = header.pixel.bitsAllocated / 8;
  if (header.pixel.bitsAllocated % 8 != 0 || layout.bytesPerSample < 1 || layout.bytesPerSample > 4 ||
      layout.bytesPerSample == 3)
    throwBadInput(where_, "(0028,0100) BitsAllocated " + std::to_string(header.pixel.bitsAllocated) + " in RLE");
  const auto bytes = static_cast<size_t>(frameByteCount(header.pixel));
  ensureBuffer(bytes);
  decodeRleFrame(stream, layout, std::span<uint8_t>(buffer_.get(), bytes), where_, frame);
  bufferToHu(header, out);
}

std::vector<uint8_t> FrameDecoder::frameStream(size_t frame, bool (*startsFrame)(std::span<const uint8_t>)) {
  DcmPixelData* pixelData = findPixelData(*file_.getDataset());
  DcmPixelSequence* sequence = pixelData ? encapsulatedFragments(*pixelData) : nullptr;
  if (!sequence)
    throwBadInput(where_, kPixelDataTag + ": " + transferSyntaxLabel(syntax_) + " without encapsulated pixel data");
  const std::vector<Fragment> fragments = loadFragments(*sequence, where_);
  const std::vector<uint32_t> table = basicOffsetTable(*sequence, where_);
  const auto [first, last] = frameFragments(fragments, table, frame, frameCount_, startsFrame, where_);
  std::vector<uint8_t> stream;
  for (size_t i = first; i < last; ++i) stream.insert(stream.end(), fragments[i].data, fragments[i].data + fragments[i].length);
  return stream;
}

void FrameDecoder::bufferToHu(const InstanceHeader& header, std::span<int16_t> out) {
  const size_t n = out.size();
  switch (header.pixel.bitsAllocated) {
    case 8:
      storedToHu(std::span<const uint8_t>(buffer_.get(), n), header.pixel, header.rescale, out);
      return;
    case 16: {
      // buffer_ comes from operator new, aligned for any fundamental type.
      const auto* words = reinterpret_cast<const uint16_t*>(buffer_.get());
      storedToHu(std::span<const uint16_t>(words, n), header.pixel, header.rescale, out);
      return;
    }
    case 32: {
      const auto* words = reinterpret_cast<const uint32_t*>(buffer_.get());
      storedToHu(std::span<const uint32_t>(words, n), header.pixel, header.rescale, out);
      return;
    }
    default:
      throwBadInput(where_, "(0028,0100) BitsAllocated " + std::to_string(header.pixel.bitsAllocated));
  }
}

void FrameDecoder::decodeJpeg2000Frame(size_t frame, const InstanceHeader& header, std::span<int16_t> out) {
  const std::vector<uint8_t> codestream = frameStream(frame, &startsJpeg2000);
  const Jpeg2000Image image = decodeJpeg2000(codestream, static_cast<uint32_t>(header.pixel.columns),
                                             static_cast<uint32_t>(header.pixel.rows), where_);
  valuesToHu(image.samples, image.isSigned, header.pixel, header.rescale, out);
}

}  // namespace divitor::dicom
