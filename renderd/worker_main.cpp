#include "renderd/worker_main.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "core/batch/render_batch.h"
#include "core/error/error.h"
#include "core/render/exam_pipeline.h"
#include "core/render/stage_cache.h"
#include "core/render/exam_publication.h"
#include "renderd/worker_process.h"

namespace divitor::renderd {

namespace fs = std::filesystem;

namespace {

// Fault injection for the tests, read here only: DIVITOR_RENDER_FAULT=
//   crash:EXAM     the worker dies of SIGSEGV before rendering EXAM
//   hang:EXAM      the worker sleeps forever (the job timeout must end it)
//   delay:SECONDS  the worker sleeps before publishing (a window for kill -9 tests)
//   stage:EXAM=NAME[,EXAM=NAME...]  stage NAME (e.g. "mandible/surface") of EXAM fails on
//                  its input: a partial exam
//   stage-transient:EXAM=NAME  the same with an I/O error: the attempt fails and is retried
struct Fault {
  std::string kind, arg;
};

Fault injectedFault() {
  const char* v = std::getenv("DIVITOR_RENDER_FAULT");
  if (!v) return {};
  const std::string s = v;
  const auto colon = s.find(':');
  if (colon == std::string::npos) return {};
  return {s.substr(0, colon), s.substr(colon + 1)};
}

render::StageFault stageFault(const Fault& fault, const std::string& exam) {
  std::size_t at = 0;
  while (at <= fault.arg.size()) {
    const std::size_t comma = std::min(fault.arg.find(',', at), fault.arg.size());
    const std::string item = fault.arg.substr(at, comma - at);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos && item.substr(0, eq) == exam)
      return {item.substr(eq + 1), fault.kind == "stage-transient"};
    at = comma + 1;
  }
  return {};
}

void report(const std::string& reason) {
  const std::string line = reason + "\n";
  [[maybe_unused]] auto n = ::write(kWorkerResultFd, line.data(), line.size());
}

}  // namespace

int runWorker(const config::Config& config, const fs::path& batchFile, long long jobId, int threads) {
  const Fault fault = injectedFault();
  fs::path staging;
  std::string stage = "batch";
  try {
    const batch::RenderBatch b = batch::readRenderBatchFile(batchFile);
    if (fault.kind == "crash" && fault.arg == b.examCode) ::raise(SIGSEGV);
    if (fault.kind == "hang" && fault.arg == b.examCode)
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    staging = render::makeStagingFolder(config.archive.examsDir(), b.examCode);
    render::PipelineOptions options;
    options.archiveRoot = config.archive.root;
    options.threads = threads;
    if (config.renderd.surfaceCache.count() > 0) options.stageCache = render::stageCacheDir(config.archive.root);
    if (fault.kind == "stage" || fault.kind == "stage-transient") options.fault = stageFault(fault, b.examCode);
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = render::renderExam(b, batchFile, staging, options, [&](const render::StageTime& st) {
      stage = st.stage;
      spdlog::info("job={} exam={} stage={} seconds={:.2f}", jobId, b.examCode, st.stage, st.seconds);
      report(stageTimeLine(st.stage, st.seconds));
    });
    for (const auto& a : result.arches)
      spdlog::info("job={} exam={} arch={} triangles={} vertices={} components={} closed={} fallback-slabs={} surface={}",
                   jobId, b.examCode, a.role, a.triangles, a.vertices, a.components, a.closed ? "yes" : "no",
                   a.fallbackSlabs, a.surfaceReused ? "reused" : "computed");
    for (const auto& role : result.teethReused)
      spdlog::info("job={} exam={} arch={} teeth=reused", jobId, b.examCode, role);
    for (const auto& o : result.outcomes)
      if (o.status != render::StageStatus::Done)
        spdlog::warn("job={} exam={} stage={} {}: {}", jobId, b.examCode, o.stage, render::stageStatusName(o.status),
                     o.reason);
    if (!result.missing.empty())
      spdlog::warn("job={} exam={} partial exam: {}", jobId, b.examCode, render::attentionOf(result.missing));
    if (fault.kind == "delay") std::this_thread::sleep_for(std::chrono::seconds(std::atoi(fault.arg.c_str())));
    stage = "publish";
    render::publishExam(staging, config.archive.examsDir(), b.examCode);
    spdlog::info("job={} exam={} published files={} seconds={:.2f}", jobId, b.examCode, result.files.size() + 1,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
  } catch (const Error& e) {
    std::error_code ec;
    if (!staging.empty()) fs::remove_all(staging, ec);
    report("stage " + stage + ": " + e.what());
    const bool permanent = e.kind() == ErrorKind::BadInput || e.kind() == ErrorKind::Unsupported;
    return permanent ? kWorkerExitBadInput : kWorkerExitFailed;
  } catch (const std::exception& e) {
    std::error_code ec;
    if (!staging.empty()) fs::remove_all(staging, ec);
    report("stage " + stage + ": " + e.what());
    return kWorkerExitFailed;
  }
}

}  // namespace divitor::renderd
