#include "core/dicom/dicom_parsing.h"

#include <cstdio>
#include <cstring>
#include <fstream>

#include <sys/mman.h>
#include <unistd.h>

#include <dcmtk/dcmdata/dcdatset.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include "core/error/error.h"

namespace divitor::dicom {

namespace fs = std::filesystem;

namespace {

constexpr size_t kSniffLength = 132;

uint16_t littleEndian16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint16_t bigEndian16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// A dataset without meta header starts with a low even group: 0008 (identifying) in
// practice, 0000/0002 in some ACR-NEMA writers, either byte order.
bool plausibleFirstGroup(uint16_t group) { return group % 2 == 0 && group <= 0x0028; }

// Throws BadInput when the leading bytes are neither Part 10 nor a bare dataset.
bool sniffPart10(std::span<const uint8_t> head, uint64_t totalSize, const std::string& where) {
  if (totalSize == 0) throwBadInput(where, "empty file (0 bytes): not DICOM");
  if (head.size() >= kSniffLength && std::memcmp(head.data() + 128, "DICM", 4) == 0) return true;
  if (head.size() < 8) throwBadInput(where, "not DICOM: " + std::to_string(totalSize) + " bytes, too short for a dataset");
  if (!plausibleFirstGroup(littleEndian16(head.data())) && !plausibleFirstGroup(bigEndian16(head.data()))) {
    char tag[32];
    std::snprintf(tag, sizeof tag, "(%02X%02X,%02X%02X)", head[1], head[0], head[3], head[2]);
    throwBadInput(where, std::string("not DICOM: no 'DICM' prefix at offset 128 and the first bytes ") + tag +
                             " do not start a dataset");
  }
  return false;
}

ParsedDicom finish(std::unique_ptr<DcmFileFormat> file, bool part10, const OFCondition& status, const std::string& where) {
  ParsedDicom parsed;
  parsed.hasMetaHeader = part10;
  OFString metaSyntax;
  if (part10 && file->getMetaInfo()) file->getMetaInfo()->findAndGetOFString(DCM_TransferSyntaxUID, metaSyntax);
  if (status.bad()) {
    const DcmXfer declared(metaSyntax.c_str());
    if (!metaSyntax.empty() && declared.getXfer() == EXS_Unknown)
      throwUnsupported(where, "(0002,0010) TransferSyntaxUID " + std::string(metaSyntax.c_str()) +
                                  " (unknown transfer syntax): dataset cannot be parsed (" + status.text() + ")");
    throwBadInput(where, std::string("cannot be parsed as DICOM: ") + status.text());
  }
  if (!metaSyntax.empty()) {
    parsed.transferSyntaxUid = metaSyntax.c_str();
  } else {
    parsed.transferSyntaxUid = DcmXfer(file->getDataset()->getOriginalXfer()).getXferID();
    parsed.transferSyntaxDetected = true;
  }
  parsed.file = std::move(file);
  return parsed;
}

}  // namespace

ParsedDicom parseDicomFile(const fs::path& path, PixelLoad load) {
  const std::string where = path.string();
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throwIo(where, "cannot open: no such file");
  if (!fs::is_regular_file(status)) throwBadInput(where, "not a regular file");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throwIo(where, "cannot read the file size");
  std::ifstream in(path, std::ios::binary);
  if (!in) throwIo(where, "cannot open for reading");
  uint8_t head[kSniffLength] = {};
  in.read(reinterpret_cast<char*>(head), kSniffLength);
  const bool part10 = sniffPart10(std::span<const uint8_t>(head, static_cast<size_t>(in.gcount())), size, where);
  in.close();

  auto file = std::make_unique<DcmFileFormat>();
  const OFCondition result =
      file->loadFile(OFFilename(path.c_str()), EXS_Unknown, EGL_noChange,
                     load == PixelLoad::Deferred ? kDeferredValueLength : DCM_MaxReadLength, ERM_autoDetect);
  ParsedDicom parsed = finish(std::move(file), part10, result, where);
  if (load == PixelLoad::Eager) {
    const OFCondition loaded = parsed.file->loadAllDataIntoMemory();
    if (loaded.bad()) throwBadInput(where, std::string("cannot read element values: ") + loaded.text());
  }
  return parsed;
}

MemoryFile::MemoryFile(std::span<const uint8_t> bytes) {
  fd_ = static_cast<int>(::memfd_create("divitor-dicom", MFD_CLOEXEC));
  if (fd_ < 0) throwIo("memfd", "cannot create an in-memory file");
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n <= 0) {
      ::close(fd_);
      throwIo("memfd", "cannot write the in-memory file");
    }
    written += static_cast<size_t>(n);
  }
  path_ = "/proc/self/fd/" + std::to_string(fd_);
}

MemoryFile::~MemoryFile() {
  if (fd_ >= 0) ::close(fd_);
}

ParsedDicom parseDicomBuffer(std::span<const uint8_t> bytes, const MemoryFile& memory, const std::string& name) {
  const bool part10 = sniffPart10(bytes.subspan(0, std::min(bytes.size(), kSniffLength)), bytes.size(), name);
  auto file = std::make_unique<DcmFileFormat>();
  const OFCondition result = file->loadFile(OFFilename(memory.path().c_str()), EXS_Unknown, EGL_noChange,
                                            kDeferredValueLength, ERM_autoDetect);
  return finish(std::move(file), part10, result, name);
}

}  // namespace divitor::dicom
