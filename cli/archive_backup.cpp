// divitor archive backup DEST [--config FILE]: a consistent backup of the archive while the
// daemons run: the index (SQLite VACUUM INTO, one snapshot), then its files, with a
// MANIFEST.sha256 of every file.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/archive/sqlite_backup.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/maintenance/archive_backup.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor archive backup DEST [--config FILE]\n"
    "\n"
    "Backs up the archive of the config into the new folder DEST (absent or empty): first a\n"
    "consistent snapshot of the index (safe while divitor-scp and divitor-renderd run), then\n"
    "dicom/, exams/ and spool/, and MANIFEST.sha256 (check it with `sha256sum -c`).\n"
    "Restore with `divitor archive restore DEST`.\n"
    "\n"
    "  --config FILE  the DIVITOR config (default: $DIVITOR_CONFIG, else the installed one)\n";

int runBackup(const std::vector<std::string>& argv) {
  const Args args(argv, {"config"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage(std::string("archive backup needs exactly one DEST\n") + kUsage);
  const config::Config cfg = config::loadConfig(config::configFileOrDefault(args.value("config").value_or("")));
  const std::filesystem::path dest = std::filesystem::absolute(args.positionals()[0]);
  const auto report = maintenance::backupArchive(cfg.archive.root, dest, [&](const std::filesystem::path& to) {
    archive::backupSqliteIndex(cfg.archive.indexPath(), to);
  });
  std::printf("backup %s: %llu files, %llu bytes (MANIFEST.sha256)\n", dest.c_str(),
              static_cast<unsigned long long>(report.files), static_cast<unsigned long long>(report.bytes));
  return 0;
}

const Registration reg{"archive backup", "back up the index and the archive's files while the daemons run", runBackup};

}  // namespace

}  // namespace divitor::cli
