#pragma once
// A daemon's log: console (stderr, so the journal gets it under systemd) and, when
// <log file=...> is set, a file. Lines are "TIME LEVEL key=value ... message" so that
// they grep by exam, series, AE or association id; never a patient name at info level.
#include <string>

#include "core/config/config.h"

namespace divitor::logging {

// Installs the default spdlog logger named `name`. Throws Io when the log file cannot
// be opened, BadInput for an unknown level.
void setupLogging(const config::LogConfig& log, const std::string& name);

}  // namespace divitor::logging
