#pragma once
// The fingerprint of a received dataset (the bytes after the Part 10 meta header): XXH3-128,
// fast enough to take on the receiving thread as the bytes stream into the file (~0.02 ms
// per 0.5 MB instance; SHA-256 cost 0.3-0.45 ms of CPU there). It is not collision
// resistant, so a duplicate is only called identical after comparing the bytes.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace divitor::ingest {

class DatasetFingerprint {
 public:
  DatasetFingerprint();
  ~DatasetFingerprint();
  DatasetFingerprint(const DatasetFingerprint&) = delete;
  DatasetFingerprint& operator=(const DatasetFingerprint&) = delete;

  void update(const void* data, std::size_t size);
  std::string value() const;  // "xxh3-128:" + 32 lower-case hex digits

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The fingerprint of the file's bytes from datasetOffset to the end. Throws Io.
std::string datasetFingerprint(const std::filesystem::path& file, std::uint64_t datasetOffset);

// Whether two fingerprints were taken with the same algorithm (their prefix), so that
// different values prove different datasets. Rows older than schema v3 hold "sha256:...".
bool comparableFingerprints(const std::string& a, const std::string& b);

// Whether the two files hold the same bytes from their dataset offsets on. Throws Io.
bool sameDatasetBytes(const std::filesystem::path& a, std::uint64_t aOffset, const std::filesystem::path& b,
                      std::uint64_t bOffset);

}  // namespace divitor::ingest
