#pragma once
// The archive both harnesses store into, and how they leave it as they found it after each
// input: every stored instance out of the index and off the disk, so that no input sees
// what an earlier one stored.
#include <filesystem>
#include <vector>

#include "core/archive/archive_index.h"
#include "core/config/config.h"

namespace divitor::fuzz {

// The archive of a harness in `root` (created): no disk-space floor, so a full /dev/shm is
// the store's own refusal, never a floor tuned for a lab's disk.
inline config::ArchiveConfig fuzzArchive(const std::filesystem::path& root) {
  std::filesystem::create_directories(root);
  config::ArchiveConfig a;
  a.root = std::filesystem::absolute(root);
  a.minFree = 0;
  return a;
}

inline void removeStoredInstances(archive::ArchiveIndex& index, const config::ArchiveConfig& archive) {
  for (;;) {
    const std::vector<archive::InstanceRecord> rows = index.listInstances(0, 1000);
    if (rows.empty()) break;
    for (const auto& row : rows) index.removeInstance(row.sopInstanceUid);
  }
  std::filesystem::remove_all(archive.dicomDir());
  std::filesystem::create_directories(archive.dicomDir());
}

}  // namespace divitor::fuzz
