#pragma once
// The render daemon's loop: take spool files into jobs, claim jobs while the schedule
// allows and a worker slot is free, run each in a WorkerProcess, renew leases, record
// the outcome (finished, or failed with the reason and retried with backoff), and log
// progress for the night.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "core/archive/archive_index.h"
#include "core/archive/job_signal.h"
#include "core/config/config.h"

namespace divitor::renderd {

struct DaemonOptions {
  bool once = false;                 // --now: render every pending job (with its retries), then exit; ignores the window
  std::filesystem::path executable;  // this binary, started again with --worker
  std::filesystem::path configFile;
  std::string owner;                 // "<host>:<pid>": the lease owner
  // Idle, the loop waits on this (a PostgreSQL notification wakes it as soon as a job is
  // pending) for at most the poll interval; nullptr: it sleeps the interval.
  archive::JobSignal* jobSignal = nullptr;
  // Hooks of the binary (systemd notifications, SIGHUP): after start-up, on every turn of
  // the loop (at least once a second), and when a stop was requested.
  std::function<void()> onStarted, onTurn, onStopping;
};

class RenderDaemon {
 public:
  RenderDaemon(const config::Config& config, archive::ArchiveIndex& index, DaemonOptions options);
  ~RenderDaemon();
  // Returns the process exit code: 0, or 1 when --now ended with failed jobs.
  int run(const std::atomic<bool>& stopRequested);

  struct State;

 private:
  std::unique_ptr<State> state_;
};

// Jobs left running by a daemon of this host that is no longer alive (kill -9, crash)
// go back to pending, and so do jobs whose lease expired. Returns how many.
int requeueAbandonedJobs(archive::ArchiveIndex& index, const std::string& host, archive::Timestamp now);

}  // namespace divitor::renderd
