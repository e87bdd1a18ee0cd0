// divitor clinic add [--lab] NAME | revoke NAME | list, with --config FILE: the API keys
// of the query endpoint. A new key is printed once; the index keeps only its SHA-256.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/archive/api_key.h"
#include "core/archive/open_index.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/protocol/exam_xml.h"
#include "core/protocol/request_xml.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor clinic add [--lab] NAME [--config FILE]\n"
    "       divitor clinic revoke NAME [--config FILE]\n"
    "       divitor clinic list [--config FILE]\n"
    "\n"
    "Manages the API keys of the exam archive query endpoint (docs/query-protocol.md).\n"
    "`add` creates the clinic (or gives an existing one a new key, ending the\n"
    "old key) and prints the new key on standard output: it is shown only this once, the\n"
    "index stores only its SHA-256. A clinic key sees only the exams whose receipt names\n"
    "the clinic; --lab makes a lab key, which sees every exam and may register receipts\n"
    "and set supplementary fields. `revoke` ends the clinic's key at once.\n"
    "\n"
    "  NAME           1..64 of A-Z a-z 0-9 . _ - (the clinic named in receipts)\n"
    "  --config FILE  the DIVITOR config (its <archive root> holds the index)\n"
    "  --lab          a lab key instead of a clinic key\n";

int runClinic(const std::vector<std::string>& argv) {
  const Args args(argv, {"config"}, {"lab", "help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const auto& words = args.positionals();
  if (words.empty()) throwUsage(std::string("clinic: add, revoke or list?\n") + kUsage);
  const std::string& action = words[0];
  const config::Config cfg = config::loadConfig(config::configFileOrDefault(args.value("config").value_or("")));
  std::filesystem::create_directories(cfg.archive.root);
  const auto indexOwner = archive::openIndex(cfg.archive);
  archive::ArchiveIndex& index = *indexOwner;

  if (action == "list") {
    if (words.size() != 1) throwUsage(std::string("clinic list takes no NAME\n") + kUsage);
    for (const archive::ClinicRecord& c : index.listClinics())
      std::printf("%-24s %-6s %-8s created %s%s\n", c.name.c_str(), archive::clinicRoleName(c.role),
                  c.revoked ? "revoked" : "active", protocol::isoTimestamp(c.createdAt).c_str(),
                  c.revoked ? (" revoked " + protocol::isoTimestamp(c.revokedAt)).c_str() : "");
    return 0;
  }
  if (words.size() != 2) throwUsage("clinic " + action + " needs exactly one NAME\n" + kUsage);
  const std::string& name = words[1];
  if (!protocol::isValidClinicName(name))
    throwUsage("clinic name '" + name + "': expected 1..64 of A-Z a-z 0-9 . _ - starting with a letter or digit");

  if (action == "add") {
    const archive::ClinicRole role = args.has("lab") ? archive::ClinicRole::Lab : archive::ClinicRole::Clinic;
    const std::string key = archive::newApiKey();
    index.addClinic(name, role, archive::apiKeyHash(key), archive::systemNow());
    std::fprintf(stderr, "%s key for '%s' created; it is shown only now, keep it safe:\n",
                 archive::clinicRoleName(role), name.c_str());
    std::printf("%s\n", key.c_str());
    return 0;
  }
  if (action == "revoke") {
    if (args.has("lab")) throwUsage("--lab is only for clinic add");
    if (!index.revokeClinic(name, archive::systemNow())) throwBadInput("clinic " + name, "no such clinic");
    std::fprintf(stderr, "key of '%s' revoked\n", name.c_str());
    return 0;
  }
  throwUsage("clinic: unknown action '" + action + "'\n" + kUsage);
}

const Registration reg{"clinic", "add or revoke query API keys of clinics and the lab", runClinic};

}  // namespace

}  // namespace divitor::cli
