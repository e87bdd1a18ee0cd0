#pragma once
// Copies a SQLite index into an empty PostgreSQL one (`divitor archive migrate`): every row
// of every table with its id, in one PostgreSQL transaction (all or nothing), then checks
// each table's row count and a content hash (SHA-256 over its rows in key order, read
// back from PostgreSQL) against the source. A dry run reads and hashes the source and
// checks the target, writing nothing.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/archive/pg_connection.h"

namespace divitor::archive {

struct TableCopy {
  std::string table;
  std::int64_t rows = 0;
  std::string sourceHash, targetHash;  // targetHash empty in a dry run
};

struct CopyReport {
  int sourceVersion = 0;  // the SQLite schema version found (migrated to the latest first unless dry run)
  bool dryRun = false;
  std::vector<TableCopy> tables;
};

// Throws BadInput when the source is not an index, the target already holds rows, or a
// count or hash differs after the copy (the transaction is then rolled back); Io when
// either database cannot be opened.
CopyReport copySqliteToPostgresql(const std::filesystem::path& sqliteFile, const PgSettings& target, bool dryRun);

}  // namespace divitor::archive
