#include "core/dicom/dcmtk_warnings.h"

#include <algorithm>
#include <mutex>

#include <dcmtk/oflog/appender.h>
#include <dcmtk/oflog/logger.h>
#include <dcmtk/oflog/spi/logevent.h>

namespace divitor::dicom {

namespace log4cplus = dcmtk::log4cplus;

namespace {

thread_local std::vector<std::string>* tSink = nullptr;

// On the "dcmtk" logger (parent of every DCMTK module's logger), which no longer hands
// its events up the hierarchy: this appender records them for the thread's capture and
// passes those the root's level allows to the root's appenders, as before.
class CaptureAppender : public log4cplus::Appender {
 public:
  CaptureAppender() { setName(DCMTK_LOG4CPLUS_TEXT("divitor-warning-capture")); }
  ~CaptureAppender() override { destructorImpl(); }
  void close() override {}

 protected:
  void append(const log4cplus::spi::InternalLoggingEvent& event) override {
    if (tSink && event.getLogLevel() >= log4cplus::WARN_LOG_LEVEL) tSink->push_back(event.getMessage().c_str());
    const log4cplus::Logger root = log4cplus::Logger::getRoot();
    if (event.getLogLevel() >= root.getChainedLogLevel()) root.callAppenders(event);
  }
};

std::mutex gSetupMutex;

// The "dcmtk" logger must let warnings through even when the root's level hides them
// (e.g. `divitor inspect` without --dcmtk-warnings sets FATAL); the appender then filters
// what reaches the console by the root's level.
void ensureInstalled() {
  const std::lock_guard lock(gSetupMutex);
  log4cplus::Logger dcmtk = log4cplus::Logger::getInstance(DCMTK_LOG4CPLUS_TEXT("dcmtk"));
  if (!dcmtk.getAppender(DCMTK_LOG4CPLUS_TEXT("divitor-warning-capture"))) {
    dcmtk.setAdditivity(false);
    dcmtk.addAppender(log4cplus::SharedAppenderPtr(new CaptureAppender));
  }
  const log4cplus::LogLevel wanted =
      std::min(log4cplus::Logger::getRoot().getChainedLogLevel(), log4cplus::WARN_LOG_LEVEL);
  if (dcmtk.getLogLevel() != wanted) dcmtk.setLogLevel(wanted);
}

}  // namespace

DcmtkWarningCapture::DcmtkWarningCapture() : previous_(tSink) {
  ensureInstalled();
  tSink = &messages_;
}

DcmtkWarningCapture::~DcmtkWarningCapture() {
  if (previous_) previous_->insert(previous_->end(), messages_.begin(), messages_.end());
  tSink = previous_;
}

}  // namespace divitor::dicom
