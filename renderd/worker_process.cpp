#include "renderd/worker_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string_view>

#include "core/error/error.h"

namespace divitor::renderd {

namespace {

std::string signalReason(int sig) {
  const char* name = sigabbrev_np(sig);
  return "worker killed by signal " + std::to_string(sig) + (name ? std::string(" (SIG") + name + ")" : "");
}

constexpr std::string_view kStageTime = "time ";

}  // namespace

std::string stageTimeLine(const std::string& stage, double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6f", seconds);
  return std::string(kStageTime) + stage + " " + text;
}

WorkerProcess::WorkerProcess(const std::vector<std::string>& argvIn, const WorkerLimits& limits)
    : deadline_(std::chrono::steady_clock::now() + limits.timeout), timeout_(limits.timeout) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throwIo("worker", "pipe() failed");
  std::vector<std::string> argv = argvIn;
  std::vector<char*> cArgv;
  for (auto& a : argv) cArgv.push_back(a.data());
  cArgv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throwIo("worker", "fork() failed");
  }
  if (pid == 0) {
    // The worker must not outlive the daemon: a kill -9 of the daemon kills it too.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(kWorkerExitFailed);
    ::dup2(fds[1], kWorkerResultFd);  // dup2 clears O_CLOEXEC on the copy
    if (limits.memoryBytes > 0) {
      const rlimit lim{limits.memoryBytes, limits.memoryBytes};
      ::setrlimit(RLIMIT_AS, &lim);
    }
    ::execv(cArgv[0], cArgv.data());
    const char msg[] = "cannot exec the worker\n";
    [[maybe_unused]] auto n = ::write(kWorkerResultFd, msg, sizeof msg - 1);
    ::_exit(kWorkerExitFailed);
  }
  ::close(fds[1]);
  resultFd_ = fds[0];
  ::fcntl(resultFd_, F_SETFL, O_NONBLOCK);
  pid_ = pid;
}

WorkerProcess::~WorkerProcess() {
  if (!done_) terminate();
  if (resultFd_ >= 0) ::close(resultFd_);
}

void WorkerProcess::drain() {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(resultFd_, buf, sizeof buf);
    if (n <= 0) break;
    if (message_.size() < 16384) message_.append(buf, static_cast<size_t>(n));
  }
}

std::optional<WorkerOutcome> WorkerProcess::poll() {
  if (done_) return std::nullopt;
  drain();
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) {
    if (std::chrono::steady_clock::now() >= deadline_) {
      timedOut_ = true;
      ::kill(pid_, SIGKILL);
    }
    return std::nullopt;
  }
  done_ = true;
  drain();
  WorkerOutcome outcome;
  // Stage times are lines of their own; everything else is the failure's reason.
  std::string reason;
  std::istringstream lines(message_);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    if (line.rfind(kStageTime, 0) == 0) {
      const auto space = line.rfind(' ');
      char* end = nullptr;
      const double seconds = std::strtod(line.c_str() + space + 1, &end);
      if (space > kStageTime.size() && end && *end == '\0' && seconds >= 0) {
        outcome.stageSeconds.emplace_back(line.substr(kStageTime.size(), space - kStageTime.size()), seconds);
        continue;
      }
    }
    reason += (reason.empty() ? "" : "\n") + line;
  }
  message_ = reason;
  while (!message_.empty() && (message_.back() == '\n' || message_.back() == '\r')) message_.pop_back();
  if (r < 0) {
    outcome.reason = "lost the worker (waitpid failed)";
  } else if (timedOut_) {
    outcome.reason = "timed out after " + std::to_string(timeout_.count()) + " s";
  } else if (WIFSIGNALED(status)) {
    outcome.reason = signalReason(WTERMSIG(status));
  } else if (WEXITSTATUS(status) == 0) {
    outcome.success = true;
  } else {
    outcome.permanent = WEXITSTATUS(status) == kWorkerExitBadInput;
    outcome.reason = message_.empty() ? "worker exited with status " + std::to_string(WEXITSTATUS(status)) : message_;
  }
  return outcome;
}

void WorkerProcess::terminate() {
  if (done_ || pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  done_ = true;
}

}  // namespace divitor::renderd
