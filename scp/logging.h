#pragma once
// divitor-scp's log: console (stderr, so the journal gets it under systemd) and, when
// <log file=...> is set, a file. Lines name the association id, calling AE and series;
// never a patient name at info level.
#include "core/config/config.h"

namespace divitor::scp {

// Throws Io when the log file cannot be opened, BadInput for an unknown level.
void setupLogging(const config::LogConfig& log);

}  // namespace divitor::scp
