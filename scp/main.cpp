// divitor-scp [--config FILE] [--check-config] [--version]: the Storage SCP. Thin: parse arguments,
// load the config, wire core objects (index, durable store, series tracker) to the
// network and the clock, run until SIGTERM/SIGINT.
#include <signal.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "core/archive/disk_floor.h"
#include "core/archive/open_index.h"
#include "core/config/config.h"
#include "core/config/config_location.h"
#include "core/config/listeners.h"
#include "core/error/error.h"
#include "core/ingest/durable_store.h"
#include "core/ingest/series_tracker.h"
#include "core/logging/log_setup.h"
#include "core/metrics/registry.h"
#include "core/version/version.h"
#include "daemon/hangup_reload.h"
#include "daemon/liveness.h"
#include "daemon/service_manager.h"
#include "scp/query/query_server.h"
#include "scp/scp_metrics.h"
#include "scp/series_tracker_loop.h"
#include "scp/storage_server.h"

namespace {

using namespace divitor;

constexpr const char* kUsage =
    "usage: divitor-scp [--config FILE] [--check-config] [--version]\n"
    "  --config FILE    the DIVITOR config (default: $DIVITOR_CONFIG, else the installed one)\n"
    "  --check-config   validate the config, say where each listener binds, and exit (0: valid)\n"
    "  --version        print the version and git revision\n";

struct Arguments {
  std::string config;
  bool checkOnly = false;
};

Arguments parseArguments(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      args.config = argv[++i];
    } else if (a == "--check-config") {
      args.checkOnly = true;
    } else if (a == "--version") {
      std::cout << versionLine("divitor-scp") << "\n";
      std::exit(0);
    } else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      throwUsage("unknown argument '" + a + "'\n" + kUsage);
    }
  }
  args.config = config::configFileOrDefault(args.config).string();
  return args;
}

// Waits for SIGTERM/SIGINT; SIGHUP reloads meanwhile. The watchdog is pinged from here,
// only while every loop of `liveness` turns: a stuck listener gets the daemon restarted.
int waitForStopSignal(const sigset_t& signals, const config::Config& cfg, const daemon::Liveness& liveness) {
  daemon::WatchdogPing watchdog;
  bool withheld = false;
  for (;;) {
    const std::vector<daemon::Liveness::Stall> stalls = liveness.stalled();
    if (stalls.empty()) {
      if (withheld) spdlog::info("watchdog: every loop turns again");
      withheld = false;
      watchdog();
    } else if (!withheld) {
      withheld = true;
      spdlog::critical("watchdog: not vouching for this daemon any more (systemd restarts it after WatchdogSec): "
                       "stuck {}", daemon::describeStalls(stalls));
    }
    const timespec tick{1, 0};
    const int signal = sigtimedwait(&signals, nullptr, &tick);
    if (signal == SIGHUP) daemon::reloadOnHangup(cfg);
    else if (signal > 0) return signal;
  }
}

int run(const Arguments& args) {
  const config::Config cfg = config::loadConfig(args.config);
  if (args.checkOnly) {
    std::cout << args.config << ": valid (AE " << cfg.scp.aet << ", port " << cfg.scp.port << ", archive "
              << cfg.archive.root.string() << ")\n";
    for (const auto& note : config::describeListeners(cfg)) {
      std::cout << "  " << note.line << "\n";
      if (!note.warning.empty()) std::cout << "  warning: " << note.warning << "\n";
    }
    return 0;
  }
  // Nagle off on every association socket: DCMTK reads TCP_NODELAY when it accepts.
  ::setenv("TCP_NODELAY", "1", 1);
  // Signals are taken by sigwait on the main thread only: block them before any thread starts.
  sigset_t stopSignals;
  sigemptyset(&stopSignals);
  sigaddset(&stopSignals, SIGTERM);
  sigaddset(&stopSignals, SIGINT);
  sigaddset(&stopSignals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  logging::setupLogging(cfg.log, "divitor-scp");
  spdlog::info("{} config={}", versionLine("divitor-scp"), args.config);
  for (const auto& note : config::describeListeners(cfg)) {
    if (note.warning.empty()) spdlog::info("listen {}", note.line);
    else spdlog::warn("listen {}: {}", note.line, note.warning);
  }
  const ingest::FaultPlan faults = ingest::FaultPlan::fromEnvironment();
  if (faults.any()) spdlog::warn("fault injection active (DIVITOR_FAULT={})", std::getenv("DIVITOR_FAULT"));

  std::filesystem::create_directories(cfg.archive.root);
  const std::unique_ptr<archive::ArchiveIndex> indexOwner = archive::openIndex(cfg.archive);
  archive::ArchiveIndex& index = *indexOwner;
  spdlog::info("archive index: {}", archive::describeIndex(cfg.archive));
  ingest::DurableStore store(cfg.archive, index, cfg.scp.duplicatePolicy, faults);
  store.setWarningLogger([](const std::string& line) { spdlog::warn("{}", line); });
  store.setDatasetLimits(
      {cfg.scp.maxDatasetDepth, cfg.scp.maxDatasetElements, cfg.scp.maxElementLength, cfg.scp.maxInflatedSize});
  const ingest::RecoveryReport recovered = store.recover();
  spdlog::info("archive {}: recovery removed {} incoming leftover(s), {} row(s) without file; indexed {} file(s) without row; {} file(s) refused",
               cfg.archive.root.string(), recovered.incomingRemoved, recovered.rowsRemoved, recovered.filesIndexed,
               recovered.filesRefused);

  metrics::Registry registry;
  scp::ScpMetrics scpMetrics(registry);
  // The disk floor: below it C-STOREs get A700; each crossing is logged once.
  archive::DiskFloor floor(cfg.archive.root, cfg.archive.minFree);
  floor.setOnChange([&cfg, &floor](const archive::DiskFloor::State& f) {
    if (f.below)
      spdlog::error("archive {}: {} bytes free, below the floor of {} (min-free): new C-STOREs are answered A700 "
                    "(out of resources) until space is back; C-ECHO and queries go on",
                    cfg.archive.root.string(), f.free, floor.minFree());
    else
      spdlog::info("archive {}: {} bytes free, above the floor again: storing", cfg.archive.root.string(), f.free);
  });
  registry.addCollector([&floor](metrics::Registry& r) {
    const archive::DiskFloor::State f = floor.check();
    r.gauge("divitor_disk_free_bytes", "free bytes on the archive's file system").set(static_cast<double>(f.free));
    r.gauge("divitor_disk_min_free_bytes", "the floor (min-free) below which stores are refused")
        .set(static_cast<double>(floor.minFree()));
    r.gauge("divitor_disk_below_floor", "1 while free space is below min-free").set(f.below ? 1 : 0);
  });

  ingest::SeriesTrackerOptions trackerOptions;
  trackerOptions.stable = cfg.scp.stable;
  trackerOptions.archive = cfg.archive;
  trackerOptions.archRules = cfg.archRules;
  trackerOptions.trustedResenders = cfg.scp.trustedResenders;
  // Its name in series claims: several nodes on one index each complete a series once.
  {
    char host[256] = "scp";
    ::gethostname(host, sizeof host - 1);
    trackerOptions.owner = std::string(host) + ":" + std::to_string(::getpid());
  }
  ingest::SeriesTracker tracker(index, trackerOptions);
  // What the watchdog vouches for: a loop is stuck once it has not turned for half of
  // WatchdogSec (at least 2 s). The listener turns every 200 ms and the HTTP timer every
  // second; a tracker pass may complete several large series (seconds each), hence minutes.
  daemon::Liveness liveness;
  const std::chrono::milliseconds loopAllowance =
      std::max<std::chrono::milliseconds>(daemon::watchdogInterval().value_or(std::chrono::seconds(30)), std::chrono::seconds(2));
  scp::SeriesTrackerLoop trackerLoop(tracker, scp::trackerInterval(cfg.scp.stable), scpMetrics);
  trackerLoop.setLiveness(liveness.add("series-tracker", std::chrono::minutes(5)));
  trackerLoop.start();

  // The HTTP(S) query endpoint; nullptr when <query enabled="false">.
  const scp::OpsOptions ops{cfg.archive, &registry, &floor};
  const std::unique_ptr<scp::QueryServer> query =
      scp::startQueryServer(cfg, &ops, cfg.query.enabled ? &liveness.add("query-endpoint", loopAllowance) : nullptr);

  scp::StorageService service(cfg.scp, store, scpMetrics, floor);
  scp::StorageServer server(service);
  server.setLiveness(liveness.add("dicom-listener", loopAllowance), faults.listenerStallAfter);
  server.start();
  daemon::notifyReady("accepting on " + cfg.scp.bind + ":" + std::to_string(cfg.scp.port));

  const int signal = waitForStopSignal(stopSignals, cfg, liveness);
  daemon::notifyStopping("finishing associations in progress");
  if (query) query->stop();
  spdlog::info("{} received: no new associations; waiting up to {} s for those in progress", strsignal(signal),
               cfg.scp.stopTimeout.count());
  const auto grace = std::min<std::chrono::milliseconds>(cfg.scp.networkTimeout, std::chrono::seconds(5));
  if (!server.stop(cfg.scp.stopTimeout, grace)) {
    spdlog::error("an association did not end after stop-timeout + {} ms; exiting without it (nothing it sent unacknowledged is kept)",
                  grace.count());
    spdlog::shutdown();
    std::_Exit(1);
  }
  trackerLoop.stop();
  spdlog::info("stopped");
  spdlog::shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parseArguments(argc, argv));
  } catch (const divitor::Error& e) {
    std::cerr << "divitor-scp: " << e.what() << "\n";
    return divitor::exitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "divitor-scp: " << e.what() << "\n";
    return 3;
  }
}
