// divitor archive verify [--config FILE]: every stored instance and every published exam
// file against its recorded size and hash; exit 1 naming each missing or corrupt file.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/archive/sqlite_index.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/maintenance/archive_verify.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor archive verify [--config FILE]\n"
    "\n"
    "Checks every instance the index records (its file is there with the recorded size and\n"
    "dataset fingerprint) and every file of every published exam (size and SHA-256 of its\n"
    "manifest.xml). Reads only: safe while the daemons run. Prints one line per problem,\n"
    "'PATH: WHAT', and a summary; exit 0 when all is well, 1 otherwise.\n"
    "\n"
    "  --config FILE  the DIVITOR config (default: $DIVITOR_CONFIG, else the installed one)\n";

int runVerify(const std::vector<std::string>& argv) {
  const Args args(argv, {"config"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage(std::string("archive verify takes no arguments\n") + kUsage);
  const config::Config cfg = config::loadConfig(config::configFileOrDefault(args.value("config").value_or("")));
  if (!std::filesystem::exists(cfg.archive.indexPath())) throwIo(cfg.archive.indexPath().string(), "no index: nothing to verify");
  archive::SqliteIndex index(cfg.archive.indexPath());
  const auto report = maintenance::verifyArchive(index, cfg.archive.root, [](const maintenance::VerifyProblem& p) {
    std::printf("%s: %s\n", p.path.c_str(), p.what.c_str());
  });
  std::printf("verified %llu instances, %llu files of %llu exams: %s\n",
              static_cast<unsigned long long>(report.instancesChecked),
              static_cast<unsigned long long>(report.examFilesChecked), static_cast<unsigned long long>(report.examsChecked),
              report.ok() ? "all match" : (std::to_string(report.problems.size()) + " problem(s)").c_str());
  return report.ok() ? 0 : 1;
}

const Registration reg{"archive verify", "check every stored instance and exam file against its recorded hash", runVerify};

}  // namespace

}  // namespace divitor::cli
