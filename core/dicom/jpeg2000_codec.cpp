#include "core/dicom/jpeg2000_codec.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <openjpeg.h>

#include "core/error/error.h"

namespace divitor::dicom {

namespace {

constexpr uint8_t kCodestreamStart[] = {0xFF, 0x4F, 0xFF, 0x51};
constexpr uint8_t kJp2Signature[] = {0x00, 0x00, 0x00, 0x0C, 0x6A, 0x50, 0x20, 0x20};

struct MemoryReader {
  std::span<const uint8_t> data;
  size_t offset = 0;
};

OPJ_SIZE_T readBytes(void* buffer, OPJ_SIZE_T count, void* user) {
  auto* r = static_cast<MemoryReader*>(user);
  if (r->offset >= r->data.size()) return static_cast<OPJ_SIZE_T>(-1);
  const size_t n = std::min<size_t>(count, r->data.size() - r->offset);
  std::memcpy(buffer, r->data.data() + r->offset, n);
  r->offset += n;
  return n;
}

OPJ_OFF_T skipBytes(OPJ_OFF_T count, void* user) {
  auto* r = static_cast<MemoryReader*>(user);
  const auto remaining = static_cast<OPJ_OFF_T>(r->data.size() - r->offset);
  const OPJ_OFF_T step = std::clamp<OPJ_OFF_T>(count, -static_cast<OPJ_OFF_T>(r->offset), remaining);
  r->offset = static_cast<size_t>(static_cast<OPJ_OFF_T>(r->offset) + step);
  return step;
}

OPJ_BOOL seekTo(OPJ_OFF_T position, void* user) {
  auto* r = static_cast<MemoryReader*>(user);
  if (position < 0 || static_cast<uint64_t>(position) > r->data.size()) return OPJ_FALSE;
  r->offset = static_cast<size_t>(position);
  return OPJ_TRUE;
}

void collectMessage(const char* message, void* user) {
  auto* text = static_cast<std::string*>(user);
  if (!text->empty()) return;  // the first error is the cause
  *text = message;
  while (!text->empty() && (text->back() == '\n' || text->back() == '\r')) text->pop_back();
}

void ignoreMessage(const char*, void*) {}

struct CodecDeleter {
  void operator()(opj_codec_t* c) const { opj_destroy_codec(c); }
};
struct StreamDeleter {
  void operator()(opj_stream_t* s) const { opj_stream_destroy(s); }
};
struct ImageDeleter {
  void operator()(opj_image_t* i) const { opj_image_destroy(i); }
};

}  // namespace

bool startsJpeg2000(std::span<const uint8_t> bytes) {
  return (bytes.size() >= sizeof kCodestreamStart && std::memcmp(bytes.data(), kCodestreamStart, sizeof kCodestreamStart) == 0) ||
         (bytes.size() >= sizeof kJp2Signature && std::memcmp(bytes.data(), kJp2Signature, sizeof kJp2Signature) == 0);
}

Jpeg2000Image decodeJpeg2000(std::span<const uint8_t> stream, uint32_t expectedWidth, uint32_t expectedHeight,
                             const std::string& where) {
  const std::string what = "JPEG 2000 pixel data: ";
  if (!startsJpeg2000(stream)) throwBadInput(where, what + "fragment does not start a JPEG 2000 codestream");
  const bool jp2 = stream[0] == 0x00;
  std::unique_ptr<opj_codec_t, CodecDeleter> codec(opj_create_decompress(jp2 ? OPJ_CODEC_JP2 : OPJ_CODEC_J2K));
  if (!codec) throwBadInput(where, what + "OpenJPEG cannot create a decoder");
  std::string error;
  opj_set_error_handler(codec.get(), collectMessage, &error);
  opj_set_warning_handler(codec.get(), ignoreMessage, nullptr);
  opj_set_info_handler(codec.get(), ignoreMessage, nullptr);
  opj_dparameters_t parameters;
  opj_set_default_decoder_parameters(&parameters);
  if (!opj_setup_decoder(codec.get(), &parameters)) throwBadInput(where, what + "decoder set-up failed: " + error);

  MemoryReader reader{stream, 0};
  std::unique_ptr<opj_stream_t, StreamDeleter> input(opj_stream_create(OPJ_J2K_STREAM_CHUNK_SIZE, OPJ_TRUE));
  if (!input) throwBadInput(where, what + "OpenJPEG cannot create a stream");
  opj_stream_set_user_data(input.get(), &reader, nullptr);
  opj_stream_set_user_data_length(input.get(), stream.size());
  opj_stream_set_read_function(input.get(), readBytes);
  opj_stream_set_skip_function(input.get(), skipBytes);
  opj_stream_set_seek_function(input.get(), seekTo);

  opj_image_t* rawImage = nullptr;
  if (!opj_read_header(input.get(), codec.get(), &rawImage))
    throwBadInput(where, what + "corrupt header" + (error.empty() ? "" : ": " + error));
  std::unique_ptr<opj_image_t, ImageDeleter> image(rawImage);
  const uint32_t width = image->x1 - image->x0;
  const uint32_t height = image->y1 - image->y0;
  if (image->numcomps < 1 || width != expectedWidth || height != expectedHeight)
    throwBadInput(where, what + "codestream is " + std::to_string(width) + "x" + std::to_string(height) + " with " +
                             std::to_string(image->numcomps) + " components, (0028,0011) Columns x (0028,0010) Rows say " +
                             std::to_string(expectedWidth) + "x" + std::to_string(expectedHeight));
  if (!opj_decode(codec.get(), input.get(), image.get()) || !opj_end_decompress(codec.get(), input.get()))
    throwBadInput(where, what + "corrupt codestream" + (error.empty() ? "" : ": " + error));

  const opj_image_comp_t& c = image->comps[0];
  if (!c.data || c.w != width || c.h != height || c.dx != 1 || c.dy != 1)
    throwBadInput(where, what + "first component is subsampled or empty");
  Jpeg2000Image out;
  out.width = width;
  out.height = height;
  out.precision = c.prec;
  out.isSigned = c.sgnd != 0;
  out.samples.assign(c.data, c.data + static_cast<size_t>(width) * height);
  return out;
}

}  // namespace divitor::dicom
