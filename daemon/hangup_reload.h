#pragma once
// SIGHUP in both daemons: reopen the log file (after logrotate or a move) and apply what
// can change without dropping associations or jobs: the log level. The config file is
// read again and checked; other changed sections are named in the log as needing a
// restart, and a config that no longer loads is reported and ignored.
#include "core/config/config.h"

namespace divitor::daemon {

// `running` is the config the daemon started with; returns nothing, never throws.
void reloadOnHangup(const config::Config& running);

}  // namespace divitor::daemon
