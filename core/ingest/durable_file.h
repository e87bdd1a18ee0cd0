#pragma once
// The fsync steps that make a stored file survive a crash: the file's bytes, then the
// directory entry that names it (a rename is only durable once its directory is synced).
#include <filesystem>

namespace divitor::ingest {

// Throw Io naming the path on failure. syncFile uses fdatasync (data, size and block map).
void syncFile(const std::filesystem::path& file);
void syncDirectory(const std::filesystem::path& directory);

// Creates root/relative component by component; each directory created is made durable
// by syncing its parent. Precondition: root exists.
void createDirectoriesDurably(const std::filesystem::path& root, const std::filesystem::path& relative);

// rename(2) from → to (same file system) only; the caller makes it durable by syncing to's
// directory. Throws Io on failure.
void renameFile(const std::filesystem::path& from, const std::filesystem::path& to);

// rename(2) from → to (same file system), then syncs to's directory. from's directory
// is not synced: a name left behind there (incoming/) is removed at the next start.
// Throws Io on failure.
void renameDurably(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace divitor::ingest
