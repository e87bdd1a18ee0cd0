#include "core/archive/open_index.h"

#include "core/archive/pg_index.h"
#include "core/archive/sqlite_index.h"

namespace divitor::archive {

PgSettings pgSettings(const config::ArchiveConfig& archive) { return {archive.connection, archive.passwordFile}; }

std::unique_ptr<ArchiveIndex> openIndex(const config::ArchiveConfig& archive) {
  if (archive.index == config::IndexKind::Postgresql) return std::make_unique<PgIndex>(pgSettings(archive));
  SqliteOptions options;
  options.fullSync = archive.fullSync;
  return std::make_unique<SqliteIndex>(archive.indexPath(), options);
}

std::unique_ptr<JobSignal> openJobSignal(const config::ArchiveConfig& archive) {
  if (archive.index == config::IndexKind::Postgresql) return std::make_unique<PgJobSignal>(pgSettings(archive));
  return std::make_unique<TimeoutJobSignal>();
}

std::string describeIndex(const config::ArchiveConfig& archive) {
  if (archive.index == config::IndexKind::Postgresql) return describeConnection(archive.connection);
  return "sqlite " + archive.indexPath().string();
}

}  // namespace divitor::archive
