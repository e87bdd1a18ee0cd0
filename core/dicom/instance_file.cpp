#include "core/dicom/instance_file.h"

#include <mutex>
#include <vector>

#include "core/dicom/dicom_parsing.h"
#include "core/dicom/frame_decoding.h"
#include "core/dicom/header_extraction.h"
#include "core/error/error.h"

namespace divitor::dicom {

struct InstanceFile::Impl {
  std::string name;
  std::unique_ptr<MemoryFile> memory;  // fromBuffer only: the copy DCMTK reads, kept while file lives
  std::unique_ptr<DcmFileFormat> file;
  GenericHeader header;
  std::unique_ptr<FrameDecoder> decoder;
  std::mutex decodeMutex;  // DCMTK's deferred loading and the decoder's caches are not thread-safe
};

namespace {

std::unique_ptr<InstanceFile::Impl> build(std::unique_ptr<InstanceFile::Impl> impl, ParsedDicom parsed,
                                          const std::string& fileName) {
  const TransferSyntax syntax = describeTransferSyntax(parsed.transferSyntaxUid);
  const HeaderSource source{impl->name, fileName, parsed.transferSyntaxUid, parsed.transferSyntaxDetected};
  impl->header = extractHeader(*parsed.file, source, syntax);
  impl->file = std::move(parsed.file);
  impl->decoder = std::make_unique<FrameDecoder>(*impl->file, syntax, impl->header.instances.size(), impl->name);
  return impl;
}

// DCMTK and the standard library throw only on exhaustion; a hostile file must not
// escape as anything but divitor::Error.
template <typename Fn>
auto guarded(const std::string& where, Fn&& fn) {
  try {
    return fn();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throwBadInput(where, "out of memory while reading: declared sizes are absurd");
  } catch (const std::exception& e) {
    throwBadInput(where, std::string("cannot be read: ") + e.what());
  }
}

}  // namespace

InstanceFile::InstanceFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InstanceFile::InstanceFile(InstanceFile&&) noexcept = default;
InstanceFile& InstanceFile::operator=(InstanceFile&&) noexcept = default;
InstanceFile::~InstanceFile() = default;

InstanceFile InstanceFile::open(const std::filesystem::path& path, PixelLoad load) {
  return guarded(path.string(), [&] {
    auto impl = std::make_unique<Impl>();
    impl->name = path.string();
    ParsedDicom parsed = parseDicomFile(path, load);
    return InstanceFile(build(std::move(impl), std::move(parsed), path.filename().string()));
  });
}

InstanceFile InstanceFile::fromBuffer(std::span<const uint8_t> bytes, const std::string& name) {
  return guarded(name, [&] {
    auto impl = std::make_unique<Impl>();
    impl->name = name;
    impl->memory = std::make_unique<MemoryFile>(bytes);
    ParsedDicom parsed = parseDicomBuffer(bytes, *impl->memory, name);
    return InstanceFile(build(std::move(impl), std::move(parsed), ""));
  });
}

const GenericHeader& InstanceFile::header() const { return impl_->header; }
size_t InstanceFile::frameCount() const { return impl_->header.instances.size(); }
const std::string& InstanceFile::name() const { return impl_->name; }

void InstanceFile::decodeHu(size_t frame, std::span<int16_t> out) const {
  guarded(impl_->name, [&] {
    std::lock_guard lock(impl_->decodeMutex);
    if (frame >= impl_->header.instances.size())
      throw Error(ErrorKind::Internal, impl_->name,
                  "frame " + std::to_string(frame) + " requested, the file has " + std::to_string(frameCount()));
    impl_->decoder->decodeHu(frame, impl_->header.instances[frame], out);
    return 0;
  });
}

}  // namespace divitor::dicom
