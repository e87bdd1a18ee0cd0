#pragma once
// SHA-256 (OpenSSL libcrypto) as lower-case hex: content hashes for duplicate detection
// and manifests, and the stored form of API keys.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace divitor::archive {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  std::string hexDigest();  // finishes; the object may not be updated afterwards

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string sha256Hex(std::string_view bytes);
std::string sha256FileHex(const std::filesystem::path& file);  // throws Io naming the file

}  // namespace divitor::archive
