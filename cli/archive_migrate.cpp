// divitor archive migrate --to postgresql --connection STRING [--password-file FILE]
// [--dry-run] --config FILE: copies the config's SQLite index into an empty PostgreSQL
// index (docs/postgresql.md), verified by per-table row counts and content hashes.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/archive/index_copy.h"
#include "core/config/config.h"
#include "core/error/error.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor archive migrate --to postgresql --connection STRING [--password-file FILE]\n"
    "                               [--dry-run] --config FILE\n"
    "\n"
    "Copies the SQLite index of the config's archive (ROOT/index.sqlite) into an empty\n"
    "PostgreSQL database: every row of every table with its id, in one transaction, then\n"
    "compares each table's row count and content hash (SHA-256) with the source; any\n"
    "difference rolls the copy back. Prints one line per table. Stop divitor-scp and\n"
    "divitor-renderd first; afterwards set <archive index=\"postgresql\" connection=...>.\n"
    "\n"
    "  --to postgresql       the target backend (the only one)\n"
    "  --connection STRING   libpq connection string or URI of the target database\n"
    "  --password-file FILE  its first line is the password (else PGPASSWORD, ~/.pgpass)\n"
    "  --dry-run             read and hash the source, check the target; write nothing\n"
    "  --config FILE         the DIVITOR config naming the SQLite archive\n";

int runArchiveMigrate(const std::vector<std::string>& argv) {
  const Args args(argv, {"config", "to", "connection", "password-file"}, {"dry-run", "help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage(std::string("archive migrate takes no positional argument\n") + kUsage);
  if (args.required("to") != "postgresql") throwUsage(std::string("--to must be postgresql\n") + kUsage);
  const config::Config cfg = config::loadConfig(args.required("config"));
  if (cfg.archive.index != config::IndexKind::Sqlite)
    throwUsage("the config's archive index is already PostgreSQL; migrate from a config with the SQLite index");
  archive::PgSettings target{args.required("connection"), args.value("password-file").value_or("")};
  const bool dryRun = args.has("dry-run");
  const archive::CopyReport report =
      archive::copySqliteToPostgresql(cfg.archive.indexPath(), target, dryRun);
  std::printf("%s %s (schema version %d) -> %s\n", dryRun ? "dry run:" : "migrated", cfg.archive.indexPath().c_str(),
              report.sourceVersion, archive::describeConnection(target.connection).c_str());
  std::int64_t total = 0;
  for (const archive::TableCopy& t : report.tables) {
    total += t.rows;
    if (dryRun)
      std::printf("  %-14s %10lld rows  sha256 %s\n", t.table.c_str(), static_cast<long long>(t.rows), t.sourceHash.c_str());
    else
      std::printf("  %-14s %10lld rows  sha256 %s  verified\n", t.table.c_str(), static_cast<long long>(t.rows),
                  t.targetHash.c_str());
  }
  std::printf("%s %lld rows in %zu tables\n", dryRun ? "would copy" : "copied", static_cast<long long>(total),
              report.tables.size());
  return 0;
}

const Registration kRegistration{"archive migrate", "copy the SQLite index into PostgreSQL (verified)", runArchiveMigrate};

}  // namespace

}  // namespace divitor::cli
