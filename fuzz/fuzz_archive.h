#pragma once
// Both harnesses leave the archive as they found it after each input: every stored instance
// out of the index and off the disk, so that no input sees what an earlier one stored.
#include <filesystem>
#include <vector>

#include "core/archive/archive_index.h"
#include "core/config/config.h"

namespace divitor::fuzz {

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
