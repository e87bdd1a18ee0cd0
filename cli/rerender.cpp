// divitor rerender EXAM [--batch FILE] [--reason TEXT] --config FILE: renders one exam
// again into a new version (docs/render-daemon.md, Corrections and re-render), and
// `--versions` lists the exam's published versions.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/archive/open_index.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/protocol/exam_xml.h"
#include "core/render/spool_intake.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor rerender EXAM [--batch FILE] [--reason TEXT] [--config FILE]\n"
    "       divitor rerender EXAM --versions [--config FILE]\n"
    "\n"
    "Queues EXAM to be rendered again by divitor-renderd: with --batch, an edited batch file\n"
    "(the exam's render.xml or teeth/tooth-grid.render.xml with the marks, the tooth grid or\n"
    "the threshold corrected), else the batch it was last rendered with. The new version is\n"
    "published atomically when complete; until then the previous one is served. The index\n"
    "keeps every version with when and why (--versions lists them).\n"
    "\n"
    "  --batch FILE   the corrected render batch of EXAM\n"
    "  --reason TEXT  why it is rendered again (kept with the version)\n"
    "  --versions     list the published versions instead\n"
    "  --config FILE  the DIVITOR config\n";

int runRerender(const std::vector<std::string>& argv) {
  const Args args(argv, {"config", "batch", "reason"}, {"versions", "help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage(std::string("rerender needs exactly one EXAM\n") + kUsage);
  const std::string& exam = args.positionals()[0];
  const config::Config cfg = config::loadConfig(config::configFileOrDefault(args.value("config").value_or("")));
  const auto indexOwner = archive::openIndex(cfg.archive);
  archive::ArchiveIndex& index = *indexOwner;
  if (args.has("versions")) {
    for (const archive::ExamVersion& v : index.listExamVersions(exam))
      std::printf("version %d  job %lld  published %s  reason %s%s\n", v.version, static_cast<long long>(v.job),
                  protocol::isoTimestamp(v.publishedAt).c_str(), v.reason.empty() ? "-" : v.reason.c_str(),
                  v.attention.empty() ? "" : ("  attention: " + v.attention).c_str());
    return 0;
  }
  const std::filesystem::path batchFile =
      args.value("batch") ? std::filesystem::path(*args.value("batch")) : cfg.archive.examsDir() / exam / "render.xml";
  const archive::RowId job = render::queueRerender(render::spoolFolders(cfg.archive.spoolPendingDir()), index, exam,
                                                   batchFile, args.value("reason").value_or("rendered again"),
                                                   archive::systemNow());
  std::fprintf(stderr, "exam %s queued for re-rendering as job %lld\n", exam.c_str(), static_cast<long long>(job));
  return 0;
}

const Registration reg{"rerender", "render one exam again (a corrected batch) into a new version", runRerender};

}  // namespace

}  // namespace divitor::cli
