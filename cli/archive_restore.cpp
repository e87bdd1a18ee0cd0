// divitor archive restore SRC [--config FILE]: a backup made by `archive backup` back into
// the config's archive (stopped daemons, no index there), every file checked first.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/maintenance/archive_backup.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor archive restore SRC [--config FILE]\n"
    "\n"
    "Restores the backup folder SRC into the archive of the config. Stop divitor-scp and\n"
    "divitor-renderd and move the current archive away first: a restore refuses an archive\n"
    "that holds an index. Every file is checked against SRC/MANIFEST.sha256 before anything\n"
    "is copied (a missing or corrupt one is named, exit 1); the index is written last.\n"
    "\n"
    "  --config FILE  the DIVITOR config (default: $DIVITOR_CONFIG, else the installed one)\n";

int runRestore(const std::vector<std::string>& argv) {
  const Args args(argv, {"config"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage(std::string("archive restore needs exactly one SRC\n") + kUsage);
  const config::Config cfg = config::loadConfig(config::configFileOrDefault(args.value("config").value_or("")));
  std::filesystem::create_directories(cfg.archive.root);
  const auto report = maintenance::restoreArchive(args.positionals()[0], cfg.archive.root);
  std::printf("restored %llu files, %llu bytes into %s\n", static_cast<unsigned long long>(report.files),
              static_cast<unsigned long long>(report.bytes), cfg.archive.root.c_str());
  return 0;
}

const Registration reg{"archive restore", "restore a backup into a stopped, empty archive", runRestore};

}  // namespace

}  // namespace divitor::cli
