#include "core/archive/api_key.h"

#include <openssl/rand.h>

#include <cerrno>

#include "core/archive/sha256.h"
#include "core/error/error.h"

namespace divitor::archive {

std::string newApiKey() {
  unsigned char bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1) {
    errno = 0;
    throwIo("api key", "OpenSSL RAND_bytes failed");
  }
  static const char* hex = "0123456789abcdef";
  std::string key;
  for (unsigned char b : bytes) {
    key += hex[b >> 4];
    key += hex[b & 15];
  }
  return key;
}

std::string apiKeyHash(std::string_view key) { return sha256Hex(key); }

}  // namespace divitor::archive
