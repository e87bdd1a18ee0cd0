#include "core/maintenance/archive_backup.h"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "core/archive/sha256.h"
#include "core/batch/atomic_file.h"
#include "core/error/error.h"

namespace divitor::maintenance {

namespace fs = std::filesystem;

namespace {

constexpr const char* kIndexFile = "index.sqlite";
constexpr const char* kCopiedFolders[] = {"dicom", "exams", "spool"};

void fsyncFile(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throwIo(file.string(), "cannot fsync");
  }
  ::close(fd);
}

void copyFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  if (ec) throwIo(to.parent_path().string(), "cannot create the folder: " + ec.message());
  if (!fs::copy_file(from, to, fs::copy_options::none, ec) || ec)
    throwIo(from.string() + " -> " + to.string(), "copy failed: " + ec.message());
  fsyncFile(to);
}

struct Entry {
  std::string hash, path;  // path relative to the backup folder, '/'-separated
};

std::vector<Entry> readManifest(const fs::path& backup) {
  const fs::path file = backup / kBackupManifest;
  std::ifstream in(file);
  if (!in) throwIo(file.string(), "cannot open the backup manifest");
  std::vector<Entry> entries;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = file.string() + ":" + std::to_string(number);
    // sha256sum's format: 64 hex digits, two spaces, the path.
    if (line.size() < 67 || line.compare(64, 2, "  ") != 0) throwBadInput(where, "not '<sha256>  <path>'");
    Entry e{line.substr(0, 64), line.substr(66)};
    if (e.hash.find_first_not_of("0123456789abcdef") != std::string::npos) throwBadInput(where, "not a SHA-256");
    const fs::path p(e.path);
    if (p.is_absolute() || e.path.find("..") != std::string::npos || e.path.find('\\') != std::string::npos)
      throwBadInput(where, "path '" + e.path + "' leaves the backup");
    entries.push_back(std::move(e));
  }
  return entries;
}

}  // namespace

BackupReport backupArchive(const fs::path& archiveRoot, const fs::path& dest, const IndexSnapshot& snapshotIndex) {
  if (fs::exists(dest) && !fs::is_empty(dest)) throwIo(dest.string(), "exists and is not empty: a backup goes into a new folder");
  std::error_code ec;
  fs::create_directories(dest, ec);
  if (ec) throwIo(dest.string(), "cannot create the backup folder: " + ec.message());
  BackupReport report;
  std::ostringstream manifest;
  auto record = [&](const fs::path& copy) {
    const std::string rel = fs::relative(copy, dest).generic_string();
    manifest << archive::sha256FileHex(copy) << "  " << rel << "\n";
    ++report.files;
    report.bytes += fs::file_size(copy);
  };
  // The index first: every row of the snapshot names a file that is on disk by then.
  snapshotIndex(dest / kIndexFile);
  fsyncFile(dest / kIndexFile);
  record(dest / kIndexFile);
  for (const char* folder : kCopiedFolders) {
    const fs::path from = archiveRoot / folder;
    if (!fs::is_directory(from)) continue;
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator(); ++it)
      if (it->is_regular_file() && !it->is_symlink()) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      const fs::path copy = dest / fs::relative(file, archiveRoot);
      if (!fs::exists(file)) continue;  // removed meanwhile (a staging folder published or cleaned)
      copyFile(file, copy);
      record(copy);
    }
  }
  batch::writeFileAtomically(dest / kBackupManifest, manifest.str());
  return report;
}

BackupReport restoreArchive(const fs::path& backup, const fs::path& archiveRoot) {
  if (fs::exists(archiveRoot / kIndexFile))
    throwIo((archiveRoot / kIndexFile).string(),
            "exists: stop the daemons and move the current archive away before restoring into it");
  const std::vector<Entry> entries = readManifest(backup);
  bool hasIndex = false;
  for (const Entry& e : entries) {
    const fs::path file = backup / e.path;
    if (!fs::is_regular_file(file)) throwBadInput(file.string(), "missing from the backup (listed in MANIFEST.sha256)");
    if (archive::sha256FileHex(file) != e.hash) throwBadInput(file.string(), "corrupt: its SHA-256 differs from MANIFEST.sha256");
    hasIndex = hasIndex || e.path == kIndexFile;
  }
  if (!hasIndex) throwBadInput((backup / kBackupManifest).string(), "lists no index.sqlite: not a DIVITOR backup");
  BackupReport report;
  // The index last: a restore cut short leaves no index, so it is not taken for a whole archive.
  for (const Entry& e : entries) {
    if (e.path == kIndexFile) continue;
    copyFile(backup / e.path, archiveRoot / e.path);
    ++report.files;
    report.bytes += fs::file_size(backup / e.path);
  }
  const fs::path partial = archiveRoot / (std::string(kIndexFile) + ".restoring");
  fs::remove(partial);
  copyFile(backup / kIndexFile, partial);
  fs::rename(partial, archiveRoot / kIndexFile);
  ++report.files;
  report.bytes += fs::file_size(archiveRoot / kIndexFile);
  return report;
}

}  // namespace divitor::maintenance
