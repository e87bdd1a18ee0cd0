#pragma once
// `divitor archive backup DEST` and `divitor archive restore SRC`. A backup is a folder:
// index.sqlite (a consistent snapshot taken first, while the daemons may run), then the
// archive's files (dicom/, exams/, spool/; incoming/ holds only unfinished transfers),
// and MANIFEST.sha256 listing every file with its SHA-256 (sha256sum -c reads it). Files
// that arrive after the snapshot are copied too; the SCP's start-up recovery indexes them.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace divitor::maintenance {

inline constexpr const char* kBackupManifest = "MANIFEST.sha256";

// Writes a consistent copy of the index to a new file (SQLite: archive::backupSqliteIndex;
// another backend brings its own).
using IndexSnapshot = std::function<void(const std::filesystem::path& to)>;

struct BackupReport {
  std::uint64_t files = 0, bytes = 0;  // the index included
};

// Precondition: dest does not exist or is an empty folder. Throws Io naming the file that
// could not be read or written.
BackupReport backupArchive(const std::filesystem::path& archiveRoot, const std::filesystem::path& dest,
                           const IndexSnapshot& snapshotIndex);

// Checks every file of the backup against MANIFEST.sha256 first (BadInput naming the first
// missing or corrupt one, nothing copied then), then copies them into archiveRoot.
// Precondition (checked): archiveRoot holds no index.sqlite — the daemons are stopped and
// the old archive moved away; a restore never mixes two archives.
BackupReport restoreArchive(const std::filesystem::path& backup, const std::filesystem::path& archiveRoot);

}  // namespace divitor::maintenance
