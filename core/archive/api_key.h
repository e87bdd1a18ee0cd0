#pragma once
// Clinic and lab API keys: random, shown once, stored only as their SHA-256.
#include <string>
#include <string_view>

namespace divitor::archive {

// 32 random bytes (OpenSSL RAND_bytes) as 64 lower-case hex characters. Throws Io if the
// random generator fails.
std::string newApiKey();
// What the index stores and looks keys up by: sha256Hex(key).
std::string apiKeyHash(std::string_view key);

}  // namespace divitor::archive
