#pragma once
// The archive index the config names: SQLite (index.sqlite in the archive root) or
// PostgreSQL (<archive index="postgresql" connection=... password-file=...>), and the
// job signal that goes with it.
#include <memory>

#include "core/archive/archive_index.h"
#include "core/archive/job_signal.h"
#include "core/archive/pg_connection.h"
#include "core/config/config.h"

namespace divitor::archive {

PgSettings pgSettings(const config::ArchiveConfig& archive);
// Opens (creating and migrating) the index. SQLite needs the root folder to exist.
std::unique_ptr<ArchiveIndex> openIndex(const config::ArchiveConfig& archive);
std::unique_ptr<JobSignal> openJobSignal(const config::ArchiveConfig& archive);
// "sqlite FILE" or "postgresql DB on HOST" for logs (never a password).
std::string describeIndex(const config::ArchiveConfig& archive);

}  // namespace divitor::archive
