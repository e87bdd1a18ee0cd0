#include "daemon/service_manager.h"

#include <systemd/sd-daemon.h>

#include <spdlog/spdlog.h>

#include <cstring>

namespace divitor::daemon {

namespace {

void send(const std::string& message) {
  const int rc = ::sd_notify(0, message.c_str());
  // rc 0: not under systemd (no NOTIFY_SOCKET); < 0: the socket refused it.
  if (rc < 0) spdlog::warn("sd_notify '{}' failed: {}", message.substr(0, message.find('\n')), std::strerror(-rc));
}

}  // namespace

void notifyReady(const std::string& status) { send("READY=1\nSTATUS=" + status); }
void notifyReloading() { send("RELOADING=1\nSTATUS=reloading"); }
void notifyStopping(const std::string& status) { send("STOPPING=1\nSTATUS=" + status); }
void notifyStatus(const std::string& status) { send("STATUS=" + status); }

std::optional<std::chrono::milliseconds> watchdogInterval() {
  std::uint64_t usec = 0;
  if (::sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return std::nullopt;
  return std::chrono::milliseconds(usec / 2000);
}

WatchdogPing::WatchdogPing() : interval_(watchdogInterval()) {}

void WatchdogPing::operator()() {
  if (!interval_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < *interval_ / 4) return;
  last_ = now;
  send("WATCHDOG=1");
}

}  // namespace divitor::daemon
