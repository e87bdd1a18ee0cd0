#pragma once
// The index schema as ordered migration steps: step N takes a database from version N-1
// to N, in one transaction, and records N in schema_version.
#include "core/archive/sqlite_connection.h"

namespace divitor::archive {

int latestSchemaVersion();
// 0 for an empty database. Throws BadInput when the database holds tables but no
// schema_version (it is not a DIVITOR index).
int readSchemaVersion(SqliteConnection& db);
// Applies the steps from the current version up to target. Throws BadInput when the
// database is newer than target's build knows (version > latestSchemaVersion()).
void migrateSchema(SqliteConnection& db, int target);

}  // namespace divitor::archive
