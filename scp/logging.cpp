#include "scp/logging.h"

#include <dcmtk/oflog/oflog.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <vector>

#include "core/error/error.h"

namespace divitor::scp {

void setupLogging(const config::LogConfig& log) {
  const spdlog::level::level_enum level = spdlog::level::from_str(log.level);
  if (level == spdlog::level::off && log.level != "off") throwBadInput("<log level>", "unknown level '" + log.level + "'");
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_sink_mt>()};
  if (!log.file.empty()) {
    try {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log.file.string()));
    } catch (const spdlog::spdlog_ex& e) {
      throwIo(log.file.string(), std::string("cannot open the log file: ") + e.what());
    }
  }
  auto logger = std::make_shared<spdlog::logger>("divitor-scp", sinks.begin(), sinks.end());
  logger->set_level(level);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  // DCMTK's own messages: only its warnings and errors (our worker logs the rest).
  OFLog::configure(level <= spdlog::level::trace ? OFLogger::INFO_LOG_LEVEL : OFLogger::WARN_LOG_LEVEL);
}

}  // namespace divitor::scp
