#include "core/logging/log_setup.h"

#include <sys/stat.h>

#include <dcmtk/oflog/oflog.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/dist_sink.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <vector>

#include "core/error/error.h"

namespace divitor::logging {

namespace {

constexpr const char* kFilePattern = "%Y-%m-%dT%H:%M:%S.%e %l %v";

// %* : the syslog priority of the line's level (sd-daemon(3): "<N>" prefixes).
class SyslogPriority final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    static constexpr char kPriority[] = {'7', '7', '6', '4', '3', '2', '6'};  // trace..critical, off
    const char text[] = {'<', kPriority[static_cast<int>(msg.level)], '>'};
    dest.append(text, text + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<SyslogPriority>(); }
};

// What reopenLogFile() needs to build the file sink again.
struct FileState {
  std::mutex mutex;
  std::shared_ptr<spdlog::sinks::dist_sink_mt> slot;  // holds the one file sink
  std::string path;
  config::LogConfig log;
  bool rotates = true;
};

FileState& fileState() {
  static FileState state;
  return state;
}

spdlog::sink_ptr openFileSink(const std::string& path, const config::LogConfig& log, bool rotates) {
  try {
    spdlog::sink_ptr sink;
    if (rotates) {
      sink = std::make_shared<spdlog::sinks::rotating_file_sink_mt>(path, log.maxFileSize,
                                                                    static_cast<std::size_t>(log.maxFiles - 1));
    } else {
      sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path);
    }
    sink->set_pattern(kFilePattern);
    return sink;
  } catch (const spdlog::spdlog_ex& e) {
    throwIo(path, std::string("cannot open the log file: ") + e.what());
  }
}

}  // namespace

bool stderrIsJournal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (!stream || !*stream) return false;
  unsigned long long device = 0, inode = 0;
  if (std::sscanf(stream, "%llu:%llu", &device, &inode) != 2) return false;
  struct stat st {};
  if (::fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device && static_cast<unsigned long long>(st.st_ino) == inode;
}

std::string logFileFor(const config::LogConfig& log, const std::string& program) {
  std::string path = log.file.string();
  const std::string placeholder = "{program}";
  for (std::size_t at = path.find(placeholder); at != std::string::npos; at = path.find(placeholder, at + program.size()))
    path.replace(at, placeholder.size(), program);
  return path;
}

void setupLogging(const config::LogConfig& log, const std::string& name) { setupLogging(log, LogTarget{name, "", true}); }

void setupLogging(const config::LogConfig& log, const LogTarget& target) {
  const spdlog::level::level_enum level = spdlog::level::from_str(log.level);
  if (level == spdlog::level::off && log.level != "off") throwBadInput("<log level>", "unknown level '" + log.level + "'");
  auto console = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  if (stderrIsJournal()) {
    auto formatter = std::make_unique<spdlog::pattern_formatter>();
    formatter->add_flag<SyslogPriority>('*').set_pattern("%*%l %v");
    console->set_formatter(std::move(formatter));
  } else {
    console->set_pattern(kFilePattern);
  }
  auto slot = std::make_shared<spdlog::sinks::dist_sink_mt>();
  FileState& state = fileState();
  {
    const std::lock_guard lock(state.mutex);
    state.path.clear();
    if (!log.file.empty()) {
      state.path = logFileFor(log, target.fileProgram.empty() ? target.name : target.fileProgram);
      slot->add_sink(openFileSink(state.path, log, target.rotates));
    }
    state.slot = slot;
    state.log = log;
    state.rotates = target.rotates;
  }
  std::vector<spdlog::sink_ptr> sinks{console, slot};
  auto logger = std::make_shared<spdlog::logger>(target.name, sinks.begin(), sinks.end());
  logger->set_level(level);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  // DCMTK's own messages: only its warnings and errors.
  OFLog::configure(level <= spdlog::level::debug ? OFLogger::INFO_LOG_LEVEL : OFLogger::WARN_LOG_LEVEL);
}

void reopenLogFile() {
  FileState& state = fileState();
  const std::lock_guard lock(state.mutex);
  if (!state.slot || state.path.empty()) return;
  // Opened before the old sink is dropped: when it fails, logging goes on where it was.
  spdlog::sink_ptr sink = openFileSink(state.path, state.log, state.rotates);
  state.slot->set_sinks({sink});
}

}  // namespace divitor::logging
