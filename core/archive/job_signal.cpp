#include "core/archive/job_signal.h"

#include <thread>

namespace divitor::archive {

bool TimeoutJobSignal::wait(std::chrono::milliseconds timeout) {
  std::this_thread::sleep_for(timeout);
  return false;
}

PgJobSignal::PgJobSignal(const PgSettings& settings) : db_(settings) { db_.listen("divitor_jobs"); }

bool PgJobSignal::wait(std::chrono::milliseconds timeout) { return db_.waitForNotification(timeout); }

}  // namespace divitor::archive
