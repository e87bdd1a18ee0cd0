#include "core/ingest/dataset_fingerprint.h"

#include <xxhash.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error/error.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "xxh3-128:";
constexpr std::size_t kChunk = 1 << 16;

std::ifstream openAt(const fs::path& file, std::uint64_t offset) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throwIo(file.string(), "cannot open");
  in.seekg(static_cast<std::streamoff>(offset));
  if (!in) throwIo(file.string(), "cannot seek to the dataset at byte " + std::to_string(offset));
  return in;
}

std::size_t readChunk(std::ifstream& in, std::vector<char>& buffer, const fs::path& file) {
  in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (in.bad()) throwIo(file.string(), "read failed");
  return static_cast<std::size_t>(in.gcount());
}

}  // namespace

struct DatasetFingerprint::State {
  XXH3_state_t* xxh = nullptr;
};

DatasetFingerprint::DatasetFingerprint() : state_(std::make_unique<State>()) {
  state_->xxh = XXH3_createState();
  if (!state_->xxh || XXH3_128bits_reset(state_->xxh) != XXH_OK) {
    XXH3_freeState(state_->xxh);
    errno = ENOMEM;
    throwIo("fingerprint", "cannot start an XXH3 state");
  }
}

DatasetFingerprint::~DatasetFingerprint() { XXH3_freeState(state_->xxh); }

void DatasetFingerprint::update(const void* data, std::size_t size) {
  if (size > 0) XXH3_128bits_update(state_->xxh, data, size);
}

std::string DatasetFingerprint::value() const {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state_->xxh));
  static const char* hex = "0123456789abcdef";
  std::string out = kPrefix;
  for (unsigned char byte : canonical.digest) {
    out += hex[byte >> 4];
    out += hex[byte & 15];
  }
  return out;
}

std::string datasetFingerprint(const fs::path& file, std::uint64_t datasetOffset) {
  std::ifstream in = openAt(file, datasetOffset);
  DatasetFingerprint fingerprint;
  std::vector<char> buffer(kChunk);
  while (const std::size_t n = readChunk(in, buffer, file)) fingerprint.update(buffer.data(), n);
  return fingerprint.value();
}

bool comparableFingerprints(const std::string& a, const std::string& b) {
  const auto algorithm = [](const std::string& f) { return f.substr(0, f.find(':')); };
  return a.find(':') != std::string::npos && algorithm(a) == algorithm(b);
}

bool sameDatasetBytes(const fs::path& a, std::uint64_t aOffset, const fs::path& b, std::uint64_t bOffset) {
  std::error_code ec1, ec2;
  const std::uintmax_t sizeA = fs::file_size(a, ec1), sizeB = fs::file_size(b, ec2);
  if (ec1) throwIo(a.string(), "cannot stat: " + ec1.message());
  if (ec2) throwIo(b.string(), "cannot stat: " + ec2.message());
  if (sizeA < aOffset || sizeB < bOffset || sizeA - aOffset != sizeB - bOffset) return false;
  std::ifstream inA = openAt(a, aOffset), inB = openAt(b, bOffset);
  std::vector<char> bufA(kChunk), bufB(kChunk);
  for (;;) {
    const std::size_t n = readChunk(inA, bufA, a);
    if (readChunk(inB, bufB, b) != n) return false;
    if (n == 0) return true;
    if (std::memcmp(bufA.data(), bufB.data(), n) != 0) return false;
  }
}

}  // namespace divitor::ingest
