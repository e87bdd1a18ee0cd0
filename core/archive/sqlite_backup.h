#pragma once
// A consistent copy of a live SQLite index (WAL: a plain file copy is not safe while the
// daemons write): VACUUM INTO reads one snapshot and writes a compact new database.
#include <filesystem>

namespace divitor::archive {

class SqliteConnection;

// Precondition: `to` does not exist (VACUUM INTO refuses to overwrite). Throws Io naming
// both files when SQLite refuses; the copy is fsynced before this returns.
void backupSqliteIndex(SqliteConnection& db, const std::filesystem::path& to);
// The same from a path (opens its own connection).
void backupSqliteIndex(const std::filesystem::path& index, const std::filesystem::path& to);

}  // namespace divitor::archive
