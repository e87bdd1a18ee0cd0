#include "daemon/hangup_reload.h"

#include <spdlog/spdlog.h>

#include <string>
#include <vector>

#include "core/error/error.h"
#include "core/logging/log_setup.h"
#include "daemon/service_manager.h"

namespace divitor::daemon {

void reloadOnHangup(const config::Config& running) {
  notifyReloading();
  try {
    logging::reopenLogFile();
  } catch (const Error& e) {
    spdlog::error("SIGHUP: {} (logging goes on to the previous file)", e.what());
  }
  try {
    const config::Config next = config::loadConfig(running.file);
    spdlog::default_logger()->set_level(spdlog::level::from_str(next.log.level));
    std::vector<std::string> restart;
    if (next.archive != running.archive) restart.push_back("archive");
    if (next.scp != running.scp) restart.push_back("scp");
    if (next.archRules != running.archRules) restart.push_back("arch-rules");
    if (next.query != running.query) restart.push_back("query");
    if (next.renderd != running.renderd) restart.push_back("renderd");
    if (next.log.file != running.log.file || next.log.maxFileSize != running.log.maxFileSize ||
        next.log.maxFiles != running.log.maxFiles)
      restart.push_back("log file");
    std::string pending;
    for (const auto& s : restart) pending += (pending.empty() ? "" : ", ") + s;
    spdlog::info("SIGHUP: log file reopened, log level {}{}", next.log.level,
                 pending.empty() ? "" : "; changed, applied at the next restart: " + pending);
  } catch (const Error& e) {
    spdlog::error("SIGHUP: config {} not reloaded: {}", running.file.string(), e.what());
  }
  notifyReady("running");
}

}  // namespace divitor::daemon
