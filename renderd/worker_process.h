#pragma once
// A render job's worker: a child process (this binary with --worker) with a memory
// limit, killed when the daemon dies (PR_SET_PDEATHSIG) or when its time is up. On a pipe
// it reports each stage's duration as it ends ("time STAGE SECONDS") and a failure's
// reason as one line.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace divitor::renderd {

struct WorkerLimits {
  std::chrono::seconds timeout{3600};
  std::uint64_t memoryBytes = 0;  // 0: no limit (ASan builds cannot take an address-space limit)
};

// How a worker ended.
struct WorkerOutcome {
  bool success = false;
  bool permanent = false;  // bad input: retrying cannot help
  std::string reason;      // empty on success
  std::vector<std::pair<std::string, double>> stageSeconds;  // the stages that ended, in order
};

// The line a worker writes when a stage ends; parsed back by WorkerProcess.
std::string stageTimeLine(const std::string& stage, double seconds);

class WorkerProcess {
 public:
  // argv[0] is the executable's path. Starts the process at once.
  WorkerProcess(const std::vector<std::string>& argv, const WorkerLimits& limits);
  ~WorkerProcess();  // kills a worker still running
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  int pid() const { return pid_; }
  // nullopt while running; kills it first when its time is up.
  std::optional<WorkerOutcome> poll();
  void terminate();  // SIGKILL and reap

 private:
  int pid_ = -1;
  int resultFd_ = -1;
  std::string message_;
  std::chrono::steady_clock::time_point deadline_;
  std::chrono::seconds timeout_;
  bool timedOut_ = false;
  bool done_ = false;
  void drain();
};

// The fd on which a worker writes its failure reason (set by WorkerProcess).
inline constexpr int kWorkerResultFd = 3;
// Worker exit codes.
inline constexpr int kWorkerExitBadInput = 1;
inline constexpr int kWorkerExitFailed = 2;

}  // namespace divitor::renderd
