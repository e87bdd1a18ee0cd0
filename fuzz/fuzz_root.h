#pragma once
// The folder a fuzz target keeps its archive in: $DIVITOR_FUZZ_ROOT, else a fresh one under
// /dev/shm (fsync is cheap on tmpfs), removed again when the process exits normally.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace divitor::fuzz {

inline std::filesystem::path fuzzRoot(const char* name) {
  static std::filesystem::path root;
  if (const char* given = std::getenv("DIVITOR_FUZZ_ROOT")) {
    root = std::filesystem::path(given) / (std::string(name) + "-" + std::to_string(::getpid()));
  } else {
    root = std::filesystem::path("/dev/shm") / ("divitor-" + std::string(name) + "-" + std::to_string(::getpid()));
  }
  std::filesystem::remove_all(root);
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  });
  return root;
}

}  // namespace divitor::fuzz
