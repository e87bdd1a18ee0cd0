// divitor-renderd: renders the night's batch files into the exam archive.
//   divitor-renderd --config FILE            run as a daemon, rendering inside the window
//   divitor-renderd --config FILE --now      render every pending job now, then exit
//   divitor-renderd --config FILE --list     list the render jobs
//   divitor-renderd --config FILE --retry EXAM   queue a failed or finished exam again
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/archive/open_index.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/error/error.h"
#include "core/logging/log_setup.h"
#include "core/version/version.h"
#include "daemon/hangup_reload.h"
#include "daemon/service_manager.h"
#include "renderd/render_daemon.h"
#include "renderd/worker_main.h"

namespace {

std::atomic<bool> gStop{false};
std::atomic<bool> gHangup{false};

void onSignal(int) { gStop = true; }
void onHangup(int) { gHangup = true; }

const char* kUsage =
    "usage: divitor-renderd [--config FILE] [--now | --list | --retry EXAM | --check-config | --version]\n"
    "  --config FILE  the DIVITOR config (default: $DIVITOR_CONFIG, else the installed one)\n"
    "  (no mode)      daemon: render pending jobs inside the configured window\n"
    "  --now          render every pending job (with its retries) now, then exit\n"
    "  --list         print every render job: id, exam, state, attempts, last error or attention\n"
    "  --retry EXAM   make the exam's failed or finished job pending again\n"
    "  --check-config validate the config file and exit\n"
    "  --version      print the version and git revision\n";

struct Options {
  std::string config, retry, worker;
  long long job = 0;
  int threads = 1;
  bool now = false, list = false, checkConfig = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) divitor::throwUsage("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--config") o.config = value();
    else if (a == "--now") o.now = true;
    else if (a == "--list") o.list = true;
    else if (a == "--check-config") o.checkConfig = true;
    else if (a == "--retry") o.retry = value();
    else if (a == "--worker") o.worker = value();
    else if (a == "--job") o.job = std::atoll(value().c_str());
    else if (a == "--threads") o.threads = std::max(1, std::atoi(value().c_str()));
    else if (a == "--version") {
      std::printf("%s\n", divitor::versionLine("divitor-renderd").c_str());
      std::exit(0);
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else divitor::throwUsage("unknown option " + a);
  }
  o.config = divitor::config::configFileOrDefault(o.config).string();
  return o;
}

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

int listJobs(divitor::archive::ArchiveIndex& index) {
  std::printf("%-6s %-24s %-9s %-8s %s\n", "job", "exam", "state", "attempts", "last error / attention");
  for (const auto& j : index.listRenderJobs(std::nullopt)) {
    // A finished partial exam: what it lacks, so the lab sees it beside the failures.
    const std::string note = j.attention.empty() ? j.lastError : "attention: " + j.attention;
    std::printf("%-6lld %-24s %-9s %-8d %s\n", static_cast<long long>(j.id), j.examCode.c_str(),
                divitor::archive::jobStateName(j.state), j.attempts, note.c_str());
  }
  return 0;
}

int run(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const auto config = divitor::config::loadConfig(o.config);
  if (o.checkConfig) {
    std::printf("%s: ok\n", o.config.c_str());
    return 0;
  }
  // A worker appends to the daemon's log file; only the daemon rotates it.
  divitor::logging::setupLogging(config.log, divitor::logging::LogTarget{
      o.worker.empty() ? "divitor-renderd" : "divitor-renderd-worker", "divitor-renderd", o.worker.empty()});
  if (!o.worker.empty()) return divitor::renderd::runWorker(config, o.worker, o.job, o.threads);

  std::filesystem::create_directories(config.archive.root);
  const auto indexOwner = divitor::archive::openIndex(config.archive);
  divitor::archive::ArchiveIndex& index = *indexOwner;
  if (o.list) return listJobs(index);
  if (!o.retry.empty()) {
    if (!index.retryExam(o.retry, divitor::archive::systemNow())) {
      std::fprintf(stderr, "divitor-renderd: exam %s has no failed or finished job to retry\n", o.retry.c_str());
      return 1;
    }
    std::printf("exam %s queued again\n", o.retry.c_str());
    return 0;
  }
  struct sigaction sa{};
  sa.sa_handler = onSignal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction hup{};
  hup.sa_handler = onHangup;
  sigaction(SIGHUP, &hup, nullptr);
  spdlog::info("{} config={}", divitor::versionLine("divitor-renderd"), o.config);
  divitor::renderd::DaemonOptions d;
  d.once = o.now;
  d.executable = std::filesystem::read_symlink("/proc/self/exe");
  d.configFile = std::filesystem::absolute(o.config);
  d.owner = hostName() + ":" + std::to_string(::getpid());
  const std::unique_ptr<divitor::archive::JobSignal> jobSignal = divitor::archive::openJobSignal(config.archive);
  d.jobSignal = jobSignal.get();
  // Every turn of the loop (at least once a second): the watchdog, and SIGHUP's reload.
  divitor::daemon::WatchdogPing watchdog;
  d.onTurn = [&] {
    watchdog();
    if (gHangup.exchange(false)) divitor::daemon::reloadOnHangup(config);
  };
  d.onStarted = [] { divitor::daemon::notifyReady("rendering inside the window"); };
  d.onStopping = [] { divitor::daemon::notifyStopping("finishing running jobs (stop-timeout), re-queueing the rest"); };
  divitor::renderd::RenderDaemon renderDaemon(config, index, d);
  const int rc = renderDaemon.run(gStop);
  spdlog::info("renderd stopped");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const divitor::Error& e) {
    std::fprintf(stderr, "divitor-renderd: %s: %s\n", divitor::kindName(e.kind()), e.what());
    return divitor::exitCode(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "divitor-renderd: internal error: %s\n", e.what());
    return 3;
  }
}
