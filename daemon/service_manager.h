#pragma once
// The daemons' side of systemd's Type=notify protocol (sd_notify(3)). Outside systemd
// (no NOTIFY_SOCKET) every call is a no-op, so the daemons run the same by hand and in tests.
#include <chrono>
#include <optional>
#include <string>

namespace divitor::daemon {

// READY=1 with a STATUS= line: start-up is over, the listeners accept.
void notifyReady(const std::string& status);
// RELOADING=1 before a SIGHUP reload; READY=1 again after it.
void notifyReloading();
// STOPPING=1 when SIGTERM arrived and in-flight work is being finished.
void notifyStopping(const std::string& status);
void notifyStatus(const std::string& status);

// Half of WatchdogSec= (how often WATCHDOG=1 must be sent), nullopt when systemd expects none.
std::optional<std::chrono::milliseconds> watchdogInterval();

// Sends WATCHDOG=1 at most once per interval/4, so a loop may call it on every turn.
// Only call it from the loop whose liveness it vouches for.
class WatchdogPing {
 public:
  WatchdogPing();
  void operator()();

 private:
  std::optional<std::chrono::milliseconds> interval_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace divitor::daemon
