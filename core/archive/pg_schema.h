#pragma once
// The index schema on PostgreSQL: the same ordered migration steps as SQLite's
// (sqlite_schema.h), written in PostgreSQL's dialect, so that version N means the same
// tables, columns and constraints on both. Step N takes a database from N-1 to N in one
// transaction under an advisory lock (several nodes starting at once apply it once).
#include "core/archive/pg_connection.h"

namespace divitor::archive {

int latestPgSchemaVersion();
// 0 for a database without tables. BadInput when its schema holds tables but no
// schema_version (it is not a DIVITOR index).
int readPgSchemaVersion(PgConnection& db);
// Applies the steps from the current version up to target; BadInput when the database is
// newer than this build knows.
void migratePgSchema(PgConnection& db, int target);

}  // namespace divitor::archive
