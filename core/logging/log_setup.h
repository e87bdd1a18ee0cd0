#pragma once
// A daemon's log: console (stderr, so the journal gets it under systemd) and, when
// <log file=...> is set, a file rotated by size (max-file-size, max-files). Lines are
// "TIME LEVEL key=value ... message" so that they grep by exam, series, AE or association
// id; never a patient name at info level. Under the journal (JOURNAL_STREAM names our
// stderr) console lines are "<N>LEVEL message": the syslog priority N lets
// `journalctl -p err` select them, and the journal keeps its own timestamp.
#include <string>

#include "core/config/config.h"

namespace divitor::logging {

struct LogTarget {
  std::string name;          // the logger's name, e.g. "divitor-renderd-worker"
  std::string fileProgram;   // replaces "{program}" in <log file>; empty: name
  bool rotates = true;       // false: append only (a worker beside its daemon, which rotates)
};

// Installs the default spdlog logger. Throws Io when the log file cannot be opened,
// BadInput for an unknown level.
void setupLogging(const config::LogConfig& log, const LogTarget& target);
void setupLogging(const config::LogConfig& log, const std::string& name);

// Closes and opens the log file again (SIGHUP after logrotate or a moved file); a no-op
// without a file. Thread-safe against concurrent logging. Throws Io when it cannot reopen
// (the previous file is kept then).
void reopenLogFile();

// The file <log file> names for this program ("{program}" replaced).
std::string logFileFor(const config::LogConfig& log, const std::string& program);

// True when stderr is the journal's stream (JOURNAL_STREAM holds its device:inode).
bool stderrIsJournal();

}  // namespace divitor::logging
