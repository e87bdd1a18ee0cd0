#pragma once
// What a render host waits on between claims: woken when a job may have become
// claimable, else after the timeout (the poll interval). With PostgreSQL, a LISTEN on
// channel divitor_jobs on its own connection (pg_schema.cpp's trigger notifies at each
// pending job); with SQLite, which has no notifications, the timeout alone.
#include <chrono>
#include <memory>

#include "core/archive/pg_connection.h"

namespace divitor::archive {

class JobSignal {
 public:
  virtual ~JobSignal() = default;
  // True when woken by a notification, false after the timeout.
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
};

// Sleeps out the timeout (an embedded index: the poll interval is the wake-up).
class TimeoutJobSignal final : public JobSignal {
 public:
  bool wait(std::chrono::milliseconds timeout) override;
};

class PgJobSignal final : public JobSignal {
 public:
  explicit PgJobSignal(const PgSettings& settings);
  bool wait(std::chrono::milliseconds timeout) override;

 private:
  PgConnection db_;
};

}  // namespace divitor::archive
